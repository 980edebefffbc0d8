//! The network side: a [`Monitor`] on a real MQTT broker ([`watch`]), and a gateway that
//! replays samples as frames ([`publish_samples`]).

use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::mpsc::{self, RecvTimeoutError, TrySendError};
use std::time::{Duration, Instant};

use rumqttc::{Client, Connection, Event, LastWill, MqttOptions, Outgoing as Out, Packet, QoS};
use serde::Serialize;

use crate::{Encoding, Frame, Monitor, WatchError};

/// The environment variables of the broker's user and password.
pub const USER_ENV: &str = "MOTORDIAG_MQTT_USER";
/// See [`USER_ENV`].
pub const PASSWORD_ENV: &str = "MOTORDIAG_MQTT_PASSWORD";

/// Largest MQTT packet sent or received (bytes): a 10 s frame at 100 kHz with voltages.
const MAX_PACKET: usize = 64 << 20;

/// A user and password for the broker (never from the command line).
#[derive(Clone, PartialEq, Eq)]
pub struct Credentials {
    /// The user name.
    pub user: String,
    /// The password.
    pub password: String,
}

impl std::fmt::Debug for Credentials {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Credentials")
            .field("user", &self.user)
            .field("password", &"…")
            .finish()
    }
}

impl Credentials {
    /// Reads a file of two lines, the user and the password (trailing blanks dropped).
    pub fn from_file(path: &std::path::Path) -> Result<Self, WatchError> {
        let err = |reason: String| WatchError::Credentials {
            path: path.display().to_string(),
            reason,
        };
        let text = std::fs::read_to_string(path).map_err(|e| err(e.to_string()))?;
        let mut lines = text.lines().map(str::trim_end);
        match (lines.next(), lines.next()) {
            (Some(user), Some(password)) if !user.is_empty() => Ok(Credentials {
                user: user.to_string(),
                password: password.to_string(),
            }),
            _ => Err(err(
                "needs two lines: the user, then the password".to_string()
            )),
        }
    }

    /// The user and password from [`USER_ENV`] and [`PASSWORD_ENV`], when the user is set.
    pub fn from_env() -> Option<Self> {
        let user = std::env::var(USER_ENV).ok().filter(|u| !u.is_empty())?;
        Some(Credentials {
            user,
            password: std::env::var(PASSWORD_ENV).unwrap_or_default(),
        })
    }
}

/// Where the broker is.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Broker {
    /// Host name or address.
    pub host: String,
    /// TCP port (1883 by default).
    pub port: u16,
    /// User and password, if the broker wants them.
    pub credentials: Option<Credentials>,
}

impl Broker {
    /// Parses `mqtt://host[:port]` (or `host[:port]`). `mqtts://` is refused: this build has
    /// no TLS (put the service beside the broker, or behind a TLS tunnel).
    pub fn parse(url: &str) -> Result<Self, WatchError> {
        let err = |reason| WatchError::BrokerUrl {
            url: url.to_string(),
            reason,
        };
        if url.starts_with("mqtts://") || url.starts_with("ssl://") {
            return Err(err("TLS is not built into this motordiag; use mqtt:// to a broker on the host or a TLS tunnel"));
        }
        let rest = url
            .strip_prefix("mqtt://")
            .or_else(|| url.strip_prefix("tcp://"))
            .unwrap_or(url);
        if rest.contains("://") {
            return Err(err("is not mqtt://host[:port]"));
        }
        let rest = rest.trim_end_matches('/');
        if rest.contains('@') {
            return Err(err("holds credentials; give them in a file (--credentials) or in MOTORDIAG_MQTT_USER and MOTORDIAG_MQTT_PASSWORD"));
        }
        let (host, port) = match rest.rsplit_once(':') {
            Some((h, p)) => (
                h,
                p.parse::<u16>()
                    .ok()
                    .filter(|&p| p > 0)
                    .ok_or_else(|| err("has a port that is not 1..65535"))?,
            ),
            None => (rest, 1883),
        };
        if host.is_empty() || host.contains('/') {
            return Err(err("has no host"));
        }
        Ok(Broker {
            host: host.to_string(),
            port,
            credentials: None,
        })
    }

    fn address(&self) -> String {
        format!("{}:{}", self.host, self.port)
    }

    fn options(&self, client_id: &str, keep_alive: Duration) -> MqttOptions {
        let mut mo = MqttOptions::new(client_id, self.host.clone(), self.port);
        mo.set_keep_alive(keep_alive.max(Duration::from_secs(1)))
            .set_clean_session(true)
            .set_max_packet_size(MAX_PACKET, MAX_PACKET);
        if let Some(c) = &self.credentials {
            mo.set_credentials(c.user.clone(), c.password.clone());
        }
        mo
    }
}

/// Settings of [`watch`].
#[derive(Debug, Clone)]
pub struct WatchOptions {
    /// The broker.
    pub broker: Broker,
    /// The MQTT client id (unique per broker: one per process).
    pub client_id: String,
    /// The service's status topic (retained; the last will says `offline` there).
    pub status_topic: String,
    /// How often the status is published.
    pub status_every: Duration,
    /// Frames waiting for the diagnosis at most; more are dropped and counted.
    pub queue: usize,
    /// The longest wait between reconnection attempts (the back-off doubles from 100 ms).
    pub reconnect_max: Duration,
    /// MQTT keep-alive.
    pub keep_alive: Duration,
}

impl WatchOptions {
    /// The defaults for `broker`: client id `motordiag-watch`, status on
    /// `motordiag/watch/status` every 5 s, a queue of 4096 frames, back-off to 5 s,
    /// keep-alive 10 s.
    pub fn new(broker: Broker) -> Self {
        WatchOptions {
            broker,
            client_id: "motordiag-watch".into(),
            status_topic: "motordiag/watch/status".into(),
            status_every: Duration::from_secs(5),
            queue: 4096,
            reconnect_max: Duration::from_secs(5),
            keep_alive: Duration::from_secs(10),
        }
    }
}

/// What [`watch`] reports as it runs.
#[derive(Debug)]
#[non_exhaustive]
pub enum WatchEvent<'e> {
    /// Connected and subscribed (`reconnect`: not the first time).
    Connected {
        /// Whether a connection was up before.
        reconnect: bool,
    },
    /// The connection failed or was lost; the next attempt is in `retry_in`.
    Disconnected {
        /// What the client found.
        reason: String,
        /// The back-off before the next attempt.
        retry_in: Duration,
    },
    /// A payload or a motor's frame could not be diagnosed (counted; the service goes on).
    Problem(&'e WatchError),
}

enum Net {
    Connected,
    Disconnected { reason: String, retry_in: Duration },
}

#[derive(Serialize)]
struct Offline<'s> {
    state: &'static str,
    shard: &'s str,
}

/// Runs `monitor` on the broker until `stop` is set: subscribes to its topic pattern (QoS 1),
/// diagnoses the frames as they come, publishes the verdicts (QoS 1) and the status every
/// [`WatchOptions::status_every`] (retained; its last will, retained, says `offline`).
///
/// A lost broker is retried with a back-off doubling from 100 ms to
/// [`WatchOptions::reconnect_max`]; on each connection the subscription is made again (a
/// clean session), and every motor's state (its diagnoser, its sequence numbers) is kept,
/// so frames lost meanwhile reach the diagnoser as a gap. Returns on `stop` (after a clean
/// disconnect, with the status `offline`), or with an error when the MQTT client fails.
pub fn watch(
    monitor: &mut Monitor<'_>,
    opts: &WatchOptions,
    stop: &AtomicBool,
    mut on_event: impl FnMut(WatchEvent<'_>),
) -> Result<(), WatchError> {
    let mut mo = opts.broker.options(&opts.client_id, opts.keep_alive);
    let shard = monitor.config().shard.to_string();
    let offline = serde_json::to_vec(&Offline {
        state: "offline",
        shard: &shard,
    })
    .map_err(WatchError::Json)?;
    mo.set_last_will(LastWill::new(
        opts.status_topic.clone(),
        offline.clone(),
        QoS::AtLeastOnce,
        true,
    ));
    let (client, connection) = Client::new(mo, 1024);
    let (tx, rx) = mpsc::sync_channel::<(String, Vec<u8>)>(opts.queue.max(1));
    let (etx, erx) = mpsc::channel::<Net>();
    let dropped = AtomicU64::new(0);
    let pattern = monitor.config().topic.as_str().to_string();
    let net_client = client.clone();
    std::thread::scope(|s| {
        let dropped = &dropped;
        s.spawn(move || {
            network(
                connection,
                &net_client,
                &pattern,
                opts.reconnect_max,
                stop,
                &tx,
                &etx,
                dropped,
            )
        });
        let result = serve(
            monitor,
            opts,
            &client,
            stop,
            &rx,
            &erx,
            dropped,
            &mut on_event,
        );
        // Tell the broker we go (a clean stop: the will is not sent, so say it ourselves).
        let _ = client.try_publish(
            opts.status_topic.clone(),
            QoS::AtLeastOnce,
            true,
            offline.clone(),
        );
        let _ = client.try_disconnect();
        stop.store(true, Ordering::SeqCst);
        result
    })
}

#[allow(clippy::too_many_arguments)]
fn network(
    mut connection: Connection,
    client: &Client,
    pattern: &str,
    reconnect_max: Duration,
    stop: &AtomicBool,
    tx: &mpsc::SyncSender<(String, Vec<u8>)>,
    etx: &mpsc::Sender<Net>,
    dropped: &AtomicU64,
) {
    let first = Duration::from_millis(100);
    let mut backoff = first;
    let mut subscribe = false;
    for event in connection.iter() {
        if stop.load(Ordering::SeqCst) {
            break;
        }
        match event {
            Ok(Event::Incoming(Packet::ConnAck(_))) => {
                backoff = first;
                subscribe = true;
                let _ = etx.send(Net::Connected);
            }
            Ok(Event::Incoming(Packet::Publish(p))) => {
                match tx.try_send((p.topic, p.payload.to_vec())) {
                    Ok(()) => {}
                    Err(TrySendError::Full(_)) => {
                        dropped.fetch_add(1, Ordering::Relaxed);
                    }
                    Err(TrySendError::Disconnected(_)) => break,
                }
            }
            Ok(Event::Outgoing(Out::Disconnect)) => break,
            Ok(_) => {}
            Err(e) => {
                let _ = etx.send(Net::Disconnected {
                    reason: e.to_string(),
                    retry_in: backoff,
                });
                let until = Instant::now() + backoff;
                while Instant::now() < until && !stop.load(Ordering::SeqCst) {
                    std::thread::sleep(Duration::from_millis(20));
                }
                backoff = (backoff * 2).min(reconnect_max.max(first));
            }
        }
        // Not from inside the event loop's own wait: the request queue may be full.
        if subscribe && client.try_subscribe(pattern, QoS::AtLeastOnce).is_ok() {
            subscribe = false;
        }
    }
}

#[allow(clippy::too_many_arguments)]
fn serve(
    monitor: &mut Monitor<'_>,
    opts: &WatchOptions,
    client: &Client,
    stop: &AtomicBool,
    rx: &mpsc::Receiver<(String, Vec<u8>)>,
    erx: &mpsc::Receiver<Net>,
    dropped: &AtomicU64,
    on_event: &mut impl FnMut(WatchEvent<'_>),
) -> Result<(), WatchError> {
    let tick_every = Duration::from_millis(100);
    let mut out = Vec::new();
    let mut next_status = Instant::now() + opts.status_every;
    let mut next_tick = Instant::now();
    let mut connected_before = false;
    while !stop.load(Ordering::SeqCst) {
        while let Ok(ev) = erx.try_recv() {
            match ev {
                Net::Connected => {
                    if connected_before {
                        monitor.note_reconnect();
                    }
                    on_event(WatchEvent::Connected {
                        reconnect: connected_before,
                    });
                    connected_before = true;
                    // The status at once: the broker may have lost the retained one.
                    next_status = Instant::now();
                }
                Net::Disconnected { reason, retry_in } => {
                    on_event(WatchEvent::Disconnected { reason, retry_in })
                }
            }
        }
        match rx.recv_timeout(Duration::from_millis(50)) {
            Ok((topic, payload)) => {
                if let Err(e) = monitor.handle(&topic, &payload, Instant::now(), &mut out) {
                    on_event(WatchEvent::Problem(&e));
                }
            }
            Err(RecvTimeoutError::Timeout) => {}
            Err(RecvTimeoutError::Disconnected) => break,
        }
        let now = Instant::now();
        if now >= next_tick {
            monitor.tick(now, &mut out);
            next_tick = now + tick_every;
        }
        if now >= next_status && connected_before {
            monitor.set_dropped(dropped.load(Ordering::Relaxed));
            out.push(monitor.status_message(&opts.status_topic, now));
            next_status = now + opts.status_every;
        }
        for m in out.drain(..) {
            if let Err(e) = client.publish(m.topic, QoS::AtLeastOnce, m.retain, m.payload) {
                // Stopping: the network thread may have gone first.
                if stop.load(Ordering::SeqCst) {
                    return Ok(());
                }
                return Err(WatchError::Client(e));
            }
        }
    }
    Ok(())
}

/// How fast [`publish_samples`] replays.
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub enum Speed {
    /// `factor` × real time (1 = as the samples were taken).
    Times(f64),
    /// As fast as the broker takes the frames (QoS 1 acknowledgements pace it).
    Max,
}

impl Speed {
    /// Parses `1x`, `2.5x`, `max`.
    pub fn parse(text: &str) -> Option<Speed> {
        if text == "max" {
            return Some(Speed::Max);
        }
        let f: f64 = text.strip_suffix('x')?.parse().ok()?;
        (f.is_finite() && f > 0.0).then_some(Speed::Times(f))
    }
}

/// Samples to replay (borrowed from a log).
#[derive(Debug, Clone, Copy)]
pub struct Samples<'s> {
    /// Sample rate (Hz).
    pub sample_rate_hz: f64,
    /// Time of the first sample (ns).
    pub t0_ns: u64,
    /// Phase a (A).
    pub ia: &'s [f64],
    /// Phase b (A).
    pub ib: &'s [f64],
    /// Phase c (A).
    pub ic: &'s [f64],
    /// Phase voltages (V), if sent.
    pub voltages: Option<[&'s [f64]; 3]>,
}

/// Settings of [`publish_samples`].
#[derive(Debug, Clone)]
pub struct PublishOptions {
    /// The broker.
    pub broker: Broker,
    /// The MQTT client id.
    pub client_id: String,
    /// The currents topic (`plant/m1/currents`).
    pub topic: String,
    /// The frame's form.
    pub encoding: Encoding,
    /// Samples per frame.
    pub frame_samples: usize,
    /// How fast.
    pub speed: Speed,
    /// The first frame's sequence number (a gateway that goes on where another run stopped).
    pub first_seq: u64,
    /// How long to wait for the broker's acknowledgements at the end.
    pub ack_timeout: Duration,
}

/// What [`publish_samples`] did.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct PublishReport {
    /// Frames published and acknowledged.
    pub frames: u64,
    /// Samples per phase.
    pub samples: u64,
    /// Payload bytes.
    pub bytes: u64,
    /// Wall time (s).
    pub elapsed_s: f64,
}

/// Publishes `samples` on [`PublishOptions::topic`] as frames (QoS 1) as a gateway would:
/// sequence numbers from [`PublishOptions::first_seq`], each frame's time that of its first
/// sample, paced at [`PublishOptions::speed`]. Returns when the broker has acknowledged
/// every frame; fails when the broker cannot be reached or the connection is lost.
pub fn publish_samples(
    samples: Samples<'_>,
    opts: &PublishOptions,
) -> Result<PublishReport, WatchError> {
    let fs = samples.sample_rate_hz;
    let n = samples.ia.len();
    let per = opts.frame_samples.clamp(1, crate::MAX_FRAME_SAMPLES);
    // Encode every frame first: a malformed log fails before anything is sent.
    let mut payloads = Vec::with_capacity(n.div_ceil(per));
    for (k, a) in (0..n).step_by(per).enumerate() {
        let b = (a + per).min(n);
        let frame = Frame {
            sample_rate_hz: fs,
            t0_ns: samples
                .t0_ns
                .saturating_add((a as f64 * 1e9 / fs).round() as u64),
            seq: opts.first_seq.wrapping_add(k as u64),
            ia: samples.ia[a..b].to_vec(),
            ib: samples.ib[a..b].to_vec(),
            ic: samples.ic[a..b].to_vec(),
            voltages: samples
                .voltages
                .map(|[va, vb, vc]| [va[a..b].to_vec(), vb[a..b].to_vec(), vc[a..b].to_vec()]),
        };
        payloads.push((a, frame.encode(opts.encoding)?));
    }
    let mo = opts
        .broker
        .options(&opts.client_id, Duration::from_secs(10));
    let (client, mut connection) = Client::new(mo, 64);
    let acked = AtomicU64::new(0);
    let done = AtomicBool::new(false);
    let (etx, erx) = mpsc::channel::<rumqttc::ConnectionError>();
    let start = Instant::now();
    let mut bytes = 0u64;
    let sent = payloads.len() as u64;
    let result = std::thread::scope(|s| {
        let acked = &acked;
        let done = &done;
        s.spawn(move || {
            for event in connection.iter() {
                match event {
                    Ok(Event::Incoming(Packet::PubAck(_))) => {
                        acked.fetch_add(1, Ordering::SeqCst);
                    }
                    Ok(Event::Outgoing(Out::Disconnect)) => break,
                    Ok(_) => {}
                    Err(e) => {
                        let _ = etx.send(e);
                        break;
                    }
                }
                if done.load(Ordering::SeqCst) {
                    break;
                }
            }
            done.store(true, Ordering::SeqCst);
        });
        let fail = |client: &Client| {
            let _ = client.try_disconnect();
            match erx.recv_timeout(Duration::from_secs(1)) {
                Ok(source) => WatchError::Connection {
                    broker: opts.broker.address(),
                    source: Box::new(source),
                },
                Err(_) => WatchError::Unacknowledged {
                    sent,
                    acked: acked.load(Ordering::SeqCst),
                    waited_s: start.elapsed().as_secs_f64(),
                },
            }
        };
        for (a, payload) in payloads {
            if let Speed::Times(f) = opts.speed {
                let due = start + Duration::from_secs_f64(a as f64 / fs / f);
                while Instant::now() < due {
                    if done.load(Ordering::SeqCst) {
                        return Err(fail(&client));
                    }
                    std::thread::sleep((due - Instant::now()).min(Duration::from_millis(20)));
                }
            }
            bytes += payload.len() as u64;
            if done.load(Ordering::SeqCst)
                || client
                    .publish(opts.topic.clone(), QoS::AtLeastOnce, false, payload)
                    .is_err()
            {
                return Err(fail(&client));
            }
        }
        let deadline = Instant::now() + opts.ack_timeout;
        while acked.load(Ordering::SeqCst) < sent {
            if done.load(Ordering::SeqCst) || Instant::now() >= deadline {
                return Err(fail(&client));
            }
            std::thread::sleep(Duration::from_millis(5));
        }
        done.store(true, Ordering::SeqCst);
        let _ = client.disconnect();
        Ok(())
    });
    result?;
    Ok(PublishReport {
        frames: sent,
        samples: n as u64,
        bytes,
        elapsed_s: start.elapsed().as_secs_f64(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn broker_urls() {
        let b = Broker::parse("mqtt://127.0.0.1:1884").unwrap();
        assert_eq!((b.host.as_str(), b.port), ("127.0.0.1", 1884));
        assert_eq!(Broker::parse("localhost").unwrap().port, 1883);
        for bad in [
            "mqtts://h:8883",
            "http://h",
            "mqtt://",
            "mqtt://h:0",
            "mqtt://h:99999",
            "mqtt://u:p@h",
        ] {
            assert!(Broker::parse(bad).is_err(), "{bad}");
        }
    }

    #[test]
    fn speeds() {
        assert_eq!(Speed::parse("1x"), Some(Speed::Times(1.0)));
        assert_eq!(Speed::parse("max"), Some(Speed::Max));
        for bad in ["0x", "-1x", "x", "fast", "1"] {
            assert_eq!(Speed::parse(bad), None, "{bad}");
        }
    }
}
