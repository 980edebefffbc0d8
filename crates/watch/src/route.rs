//! Topics and shards: which motor a message is of, where its verdicts go, which process
//! follows it.

use crate::WatchError;

/// Longest motor id accepted (bytes).
pub const MAX_ID_LEN: usize = 128;

/// A subscription pattern with one `+` level, the motor id: `plant/+/currents`.
///
/// The verdicts of motor `<id>` go to the pattern's levels up to the id, then `verdict`:
/// for `plant/+/currents`, `plant/<id>/verdict` (rolling, retained) and
/// `plant/<id>/verdict/window` (each window).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct TopicPattern {
    pattern: String,
    levels: Vec<String>,
    id_level: usize,
}

impl TopicPattern {
    /// Parses a pattern: levels separated by `/`, exactly one of them `+`, no `#`, no empty
    /// level.
    pub fn parse(pattern: &str) -> Result<Self, WatchError> {
        let err = |reason| WatchError::TopicPattern {
            pattern: pattern.to_string(),
            reason,
        };
        let levels: Vec<String> = pattern.split('/').map(str::to_string).collect();
        if levels.iter().any(String::is_empty) {
            return Err(err("has an empty level"));
        }
        if levels.iter().any(|l| l.contains('#')) {
            return Err(err("has `#`; the motor id is the one `+` level"));
        }
        let plus: Vec<usize> = (0..levels.len()).filter(|&i| levels[i] == "+").collect();
        if levels.iter().any(|l| l.contains('+') && l != "+") {
            return Err(err("has `+` inside a level"));
        }
        let [id_level] = plus[..] else {
            return Err(err(
                "needs exactly one `+` level, the motor id (plant/+/currents)",
            ));
        };
        Ok(TopicPattern {
            pattern: pattern.to_string(),
            levels,
            id_level,
        })
    }

    /// The pattern as given (what the service subscribes to).
    pub fn as_str(&self) -> &str {
        &self.pattern
    }

    /// The motor id of a topic the pattern matches.
    pub fn motor_id<'t>(&self, topic: &'t str) -> Result<&'t str, WatchError> {
        let err = |reason| WatchError::Topic {
            topic: topic.to_string(),
            reason,
        };
        let parts: Vec<&str> = topic.split('/').collect();
        if parts.len() != self.levels.len() {
            return Err(err("does not match the subscription"));
        }
        for (i, (p, l)) in parts.iter().zip(&self.levels).enumerate() {
            if i != self.id_level && p != l {
                return Err(err("does not match the subscription"));
            }
        }
        let id = parts[self.id_level];
        check_id(id).map_err(err)?;
        Ok(id)
    }

    /// The topic of motor `id`'s rolling verdict (retained).
    pub fn verdict_topic(&self, id: &str) -> String {
        let mut t = self.levels[..self.id_level].join("/");
        if !t.is_empty() {
            t.push('/');
        }
        t.push_str(id);
        t.push_str("/verdict");
        t
    }

    /// The topic of motor `id`'s window verdicts.
    pub fn window_topic(&self, id: &str) -> String {
        self.verdict_topic(id) + "/window"
    }

    /// The currents topic of motor `id` (where a gateway publishes).
    pub fn currents_topic(&self, id: &str) -> String {
        let mut levels: Vec<&str> = self.levels.iter().map(String::as_str).collect();
        levels[self.id_level] = id;
        levels.join("/")
    }
}

/// Why `id` cannot be a motor id: empty, too long, a dot name or a path separator (it names
/// the model file `<id>.json`), or a control character.
fn check_id(id: &str) -> Result<(), &'static str> {
    if id.is_empty() {
        return Err("has an empty motor id");
    }
    if id.len() > MAX_ID_LEN {
        return Err("has a motor id longer than 128 bytes");
    }
    if id.starts_with('.') || id.contains('\\') || id.chars().any(char::is_control) {
        return Err("has a motor id that starts with `.` or holds `\\` or a control character");
    }
    Ok(())
}

/// One of `count` processes that split the motors: this one follows the motors whose
/// [`stable_hash`] modulo `count` is `index`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Shard {
    /// This process's share, `0..count`.
    pub index: u32,
    /// Processes in all (≥ 1).
    pub count: u32,
}

impl Default for Shard {
    fn default() -> Self {
        Shard { index: 0, count: 1 }
    }
}

impl Shard {
    /// Parses `i/n` (`0 <= i < n`).
    pub fn parse(text: &str) -> Result<Self, WatchError> {
        let err = || WatchError::Shard {
            given: text.to_string(),
        };
        let (i, n) = text.split_once('/').ok_or_else(err)?;
        let index: u32 = i.trim().parse().map_err(|_| err())?;
        let count: u32 = n.trim().parse().map_err(|_| err())?;
        if count == 0 || index >= count {
            return Err(err());
        }
        Ok(Shard { index, count })
    }

    /// Whether this process follows motor `id`.
    pub fn owns(&self, id: &str) -> bool {
        stable_hash(id) % u64::from(self.count) == u64::from(self.index)
    }
}

impl std::fmt::Display for Shard {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}/{}", self.index, self.count)
    }
}

/// 64-bit FNV-1a of the id's bytes: the same on every platform, run and version (std's
/// hasher is seeded at random), so every process of a deployment splits the motors alike.
pub fn stable_hash(id: &str) -> u64 {
    id.bytes().fold(0xcbf2_9ce4_8422_2325, |h, b| {
        (h ^ u64::from(b)).wrapping_mul(0x0100_0000_01b3)
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_plus_level_is_the_motor_and_names_its_verdict_topics() {
        let p = TopicPattern::parse("plant/+/currents").unwrap();
        assert_eq!(p.motor_id("plant/m1/currents").unwrap(), "m1");
        assert!(p.motor_id("plant/m1/voltages").is_err());
        assert!(p.motor_id("plant/m1/currents/x").is_err());
        assert!(p.motor_id("plant//currents").is_err());
        assert!(p.motor_id("plant/../currents").is_err());
        assert_eq!(p.verdict_topic("m1"), "plant/m1/verdict");
        assert_eq!(p.window_topic("m1"), "plant/m1/verdict/window");
        assert_eq!(p.currents_topic("m7"), "plant/m7/currents");
        let q = TopicPattern::parse("+/i").unwrap();
        assert_eq!(q.verdict_topic("x"), "x/verdict");
        for bad in [
            "plant/currents",
            "plant/+/+",
            "plant/#",
            "a/b+/c",
            "a//+",
            "",
        ] {
            assert!(TopicPattern::parse(bad).is_err(), "{bad}");
        }
    }

    #[test]
    fn shards_split_the_motors_stably_and_completely() {
        // FNV-1a's published test vectors.
        assert_eq!(stable_hash(""), 0xcbf2_9ce4_8422_2325);
        assert_eq!(stable_hash("a"), 0xaf63_dc4c_8601_ec8c);
        let shards: Vec<Shard> = (0..3)
            .map(|i| Shard::parse(&format!("{i}/3")).unwrap())
            .collect();
        let mut per = [0; 3];
        for m in 0..300 {
            let id = format!("m{m}");
            let owners: Vec<usize> = (0..3).filter(|&i| shards[i].owns(&id)).collect();
            assert_eq!(owners.len(), 1);
            per[owners[0]] += 1;
        }
        assert!(per.iter().all(|&n| n > 60), "{per:?}");
        for bad in ["3/3", "1", "a/2", "0/0", "-1/2"] {
            assert!(Shard::parse(bad).is_err(), "{bad}");
        }
    }
}
