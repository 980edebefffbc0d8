//! `motordiag watch` and `publish` on a real Mosquitto broker: three motors (one healthy, two
//! faulty on different phases) replayed as a gateway would, the verdicts as a dashboard
//! receives them, a malformed payload, a broker restart in the middle, a stale motor and the
//! last will. Without `mosquitto` the test fails under CI=true and is skipped otherwise.

// Helpers of tests: a failed unwrap is a failed test.
#![allow(clippy::unwrap_used)]

use std::io::Read;
use std::net::{TcpListener, TcpStream};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use rumqttc::{Client, Event, MqttOptions, Packet, QoS};
use serde_json::Value;

use crate::common::{json, motordiag, ok};

/// The mosquitto binary: $MOTORDIAG_MOSQUITTO, on PATH, or /usr/sbin (Debian's place).
fn mosquitto() -> Option<PathBuf> {
    if let Some(p) = std::env::var_os("MOTORDIAG_MOSQUITTO") {
        return Some(PathBuf::from(p));
    }
    let path = std::env::var_os("PATH").unwrap_or_default();
    std::env::split_paths(&path)
        .chain([PathBuf::from("/usr/sbin"), PathBuf::from("/usr/local/sbin")])
        .map(|d| d.join("mosquitto"))
        .find(|p| p.is_file())
}

/// The broker, or `None` (skip) when it is not installed; under CI=true its absence fails.
fn require_mosquitto() -> Option<PathBuf> {
    let found = mosquitto();
    if found.is_none() {
        assert!(
            std::env::var("CI").as_deref() != Ok("true"),
            "mosquitto is not installed, and CI=true: .ci/run installs it (apt-get install mosquitto)"
        );
        eprintln!("skipped: mosquitto is not installed (apt-get install mosquitto)");
    }
    found
}

fn free_port() -> u16 {
    TcpListener::bind("127.0.0.1:0")
        .and_then(|l| l.local_addr())
        .expect("a free port")
        .port()
}

/// Waits (polling) until `cond` holds, or fails after `timeout` saying what it waited for.
fn wait_for(what: &str, timeout: Duration, mut cond: impl FnMut() -> bool) {
    let start = Instant::now();
    while !cond() {
        assert!(
            start.elapsed() < timeout,
            "timed out after {timeout:?} waiting for {what}"
        );
        std::thread::sleep(Duration::from_millis(50));
    }
}

const LONG: Duration = Duration::from_secs(180);

/// A mosquitto on a free localhost port, killed when dropped.
struct Broker {
    exe: PathBuf,
    conf: PathBuf,
    log: PathBuf,
    port: u16,
    child: Option<Child>,
}

impl Broker {
    fn start(exe: PathBuf, dir: &Path) -> Broker {
        let port = free_port();
        let conf = dir.join("mosquitto.conf");
        std::fs::write(
            &conf,
            format!("listener {port} 127.0.0.1\nallow_anonymous true\npersistence false\n"),
        )
        .unwrap();
        let mut b = Broker {
            exe,
            conf,
            log: dir.join("mosquitto.log"),
            port,
            child: None,
        };
        b.up();
        b
    }

    fn up(&mut self) {
        let log = std::fs::OpenOptions::new()
            .create(true)
            .append(true)
            .open(&self.log)
            .unwrap();
        let child = Command::new(&self.exe)
            .arg("-c")
            .arg(&self.conf)
            .stdout(log.try_clone().unwrap())
            .stderr(log)
            .spawn()
            .expect("mosquitto starts");
        self.child = Some(child);
        let port = self.port;
        wait_for("mosquitto to listen", Duration::from_secs(30), || {
            TcpStream::connect(("127.0.0.1", port)).is_ok()
        });
    }

    fn down(&mut self) {
        if let Some(mut c) = self.child.take() {
            let _ = c.kill();
            let _ = c.wait();
        }
    }

    fn url(&self) -> String {
        format!("mqtt://127.0.0.1:{}", self.port)
    }
}

impl Drop for Broker {
    fn drop(&mut self) {
        self.down();
    }
}

/// A child process killed when dropped.
struct Guard(Child);

impl Drop for Guard {
    fn drop(&mut self) {
        let _ = self.0.kill();
        let _ = self.0.wait();
    }
}

/// Messages received, (topic, payload), in order.
type Seen = Arc<Mutex<Vec<(String, Vec<u8>)>>>;

/// What a dashboard sees: every message on `plant/#` and `motordiag/#`, in order; it
/// reconnects and subscribes again when the broker restarts.
struct Dashboard {
    seen: Seen,
    stop: Arc<AtomicBool>,
    client: Client,
    thread: Option<std::thread::JoinHandle<()>>,
}

impl Dashboard {
    fn connect(port: u16) -> Dashboard {
        let mut mo = MqttOptions::new("test-dashboard", "127.0.0.1", port);
        mo.set_keep_alive(Duration::from_secs(5))
            .set_max_packet_size(1 << 24, 1 << 24);
        let (client, mut connection) = Client::new(mo, 100);
        let seen = Arc::new(Mutex::new(Vec::new()));
        let stop = Arc::new(AtomicBool::new(false));
        let (s, st, c) = (seen.clone(), stop.clone(), client.clone());
        let thread = std::thread::spawn(move || {
            for ev in connection.iter() {
                if st.load(Ordering::SeqCst) {
                    break;
                }
                match ev {
                    Ok(Event::Incoming(Packet::ConnAck(_))) => {
                        let _ = c.try_subscribe("plant/#", QoS::AtLeastOnce);
                        let _ = c.try_subscribe("motordiag/#", QoS::AtLeastOnce);
                    }
                    Ok(Event::Incoming(Packet::Publish(p))) => {
                        s.lock()
                            .unwrap()
                            .push((p.topic.clone(), p.payload.to_vec()));
                    }
                    Ok(_) => {}
                    Err(_) => std::thread::sleep(Duration::from_millis(100)),
                }
            }
        });
        Dashboard {
            seen,
            stop,
            client,
            thread: Some(thread),
        }
    }

    /// The JSON payloads seen on `topic`.
    fn on(&self, topic: &str) -> Vec<Value> {
        self.seen
            .lock()
            .unwrap()
            .iter()
            .filter(|(t, _)| t == topic)
            .filter_map(|(_, p)| serde_json::from_slice(p).ok())
            .collect()
    }

    fn last(&self, topic: &str) -> Option<Value> {
        self.on(topic).pop()
    }

    fn count(&self) -> usize {
        self.seen.lock().unwrap().len()
    }
}

impl Drop for Dashboard {
    fn drop(&mut self) {
        self.stop.store(true, Ordering::SeqCst);
        let _ = self.client.try_disconnect();
        if let Some(t) = self.thread.take() {
            let _ = t.join();
        }
    }
}

fn publish(d: &Path, url: &str, log: &str, motor: &str, extra: &[&str]) {
    let topic = format!("plant/{motor}/currents");
    let mut args = vec![
        "publish", log, "--broker", url, "--topic", &topic, "--speed", "max",
    ];
    args.extend_from_slice(extra);
    ok(d, &args);
}

#[test]
fn watch_diagnoses_three_motors_through_mosquitto_and_survives_a_restart() {
    let Some(exe) = require_mosquitto() else {
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    // Three motors, 4 s at 10 kHz: healthy, 10 % of phase b's turns shorted, 10 % of c's.
    let motors = [("m1", None), ("m2", Some("b")), ("m3", Some("c"))];
    for (i, (m, phase)) in motors.iter().enumerate() {
        let out = format!("{m}.mcap");
        let seed = (11 + i).to_string();
        let mut args = vec![
            "simulate",
            "-o",
            &out,
            "--duration-s",
            "4",
            "--supply-hz",
            "45",
            "--noise-pct",
            "0.5",
            "--seed",
            &seed,
        ];
        if let Some(p) = phase {
            args.extend_from_slice(&["--fault-fraction", "0.1", "--fault-phase", p]);
        }
        ok(d, &args);
    }
    // What `diagnose --json` says of each log, window by window.
    let expected: Vec<Vec<Value>> = motors
        .iter()
        .map(|(m, _)| {
            let v = json(d, &["diagnose", "--json", &format!("{m}.mcap")]);
            v[0]["per_window"].as_array().unwrap().clone()
        })
        .collect();

    let mut broker = Broker::start(exe, d);
    let url = broker.url();
    let dash = Dashboard::connect(broker.port);
    let status_topic = "motordiag/test/status";
    let watch_log = d.join("watch.log");
    let watch = Guard(
        Command::new(env!("CARGO_BIN_EXE_motordiag"))
            .args([
                "watch",
                "--broker",
                &url,
                "--name",
                "test",
                "--stale-after-s",
                "4",
                "--status-every-s",
                "0.5",
                "--reconnect-max-s",
                "0.5",
            ])
            .current_dir(d)
            .stdout(Stdio::null())
            .stderr(std::fs::File::create(&watch_log).unwrap())
            .spawn()
            .expect("watch starts"),
    );
    let watch_stderr = || {
        let mut s = String::new();
        let _ = std::fs::File::open(&watch_log).and_then(|mut f| f.read_to_string(&mut s));
        s
    };
    wait_for("the watch's status", LONG, || {
        dash.last(status_topic)
            .is_some_and(|s| s["state"] == "online")
    });

    // Phase 1: each log replayed once.
    for (m, _) in &motors {
        publish(d, &url, &format!("{m}.mcap"), m, &[]);
    }
    let windows = |m: &str| dash.on(&format!("plant/{m}/verdict/window"));
    wait_for("4 windows of each motor", LONG, || {
        motors.iter().all(|(m, _)| windows(m).len() >= 4)
    });
    for (i, (m, phase)) in motors.iter().enumerate() {
        // Every window as `diagnose --json` gives it for the file.
        assert_eq!(windows(m), expected[i], "{m}: {}", watch_stderr());
        let v = dash.last(&format!("plant/{m}/verdict")).unwrap();
        // What the dashboard got (`--nocapture` shows it).
        eprintln!("plant/{m}/verdict: {v}");
        assert_eq!(v["state"], "live", "{v}");
        let rolling = &v["rolling"];
        match phase {
            None => assert_eq!(rolling["verdict"], "healthy", "{m}: {rolling}"),
            // The built-in model's classes name no phase (a model trained with phase
            // classes would say which).
            Some(_) => assert_eq!(rolling["verdict"], "fault", "{m}: {rolling}"),
        }
    }

    // A malformed payload on a motor's topic and one on a topic of no motor.
    dash.client
        .publish(
            "plant/m2/currents",
            QoS::AtLeastOnce,
            false,
            b"not a frame".to_vec(),
        )
        .unwrap();
    dash.client
        .publish(
            "plant/m4/currents",
            QoS::AtLeastOnce,
            false,
            vec![b'M', b'D', b'C', b'F', 1],
        )
        .unwrap();
    wait_for("2 malformed payloads on the status", LONG, || {
        dash.last(status_topic).is_some_and(|s| s["malformed"] == 2)
    });
    let s = dash.last(status_topic).unwrap();
    assert_eq!(s["motors"], 3, "{s}");
    assert_eq!(s["windows"], 12, "{s}");
    assert_eq!(s["last_problem"]["topic"], "plant/m4/currents", "{s}");

    // The broker restarts: the watch reconnects and subscribes again, the motors' state kept.
    broker.down();
    let before = dash.count();
    broker.up();
    wait_for("the watch to reconnect", LONG, || {
        dash.count() > before
            && dash
                .last(status_topic)
                .is_some_and(|s| s["reconnects"].as_u64() >= Some(1))
    });
    // Phase 2: each log again, its frames going on where phase 1 stopped.
    for (m, _) in &motors {
        publish(
            d,
            &url,
            &format!("{m}.mcap"),
            m,
            &["--first-seq", "40", "--start-ns", "4000000000"],
        );
    }
    wait_for("8 windows of each motor", LONG, || {
        motors.iter().all(|(m, _)| windows(m).len() >= 8)
    });
    for (i, (m, _)) in motors.iter().enumerate() {
        let w = windows(m);
        assert_eq!(w.len(), 8, "{m}");
        for (k, win) in w[4..].iter().enumerate() {
            // The diagnoser went on: times from 4 s, no gap, the same verdicts.
            assert_eq!(win["start_s"].as_f64(), Some(4.0 + k as f64), "{m}: {win}");
            assert_eq!(win["class"], expected[i][k]["class"], "{m}: {win}");
        }
        let v = dash.last(&format!("plant/{m}/verdict")).unwrap();
        assert_eq!(
            (v["windows"].as_u64(), v["gaps"].as_u64()),
            (Some(8), Some(0)),
            "{v}"
        );
    }

    // Silent motors go stale, and say so.
    wait_for("m1 stale", LONG, || {
        dash.last("plant/m1/verdict")
            .is_some_and(|v| v["state"] == "stale")
    });
    let s = dash.last(status_topic).unwrap();
    assert_eq!(
        (s["motors"].as_u64(), s["windows"].as_u64()),
        (Some(3), Some(24)),
        "{s}"
    );
    assert_eq!(s["dropped"], 0, "{s}");

    // Killed, the watch's last will says offline.
    drop(watch);
    wait_for("the last will", LONG, || {
        dash.last(status_topic)
            .is_some_and(|s| s["state"] == "offline")
    });
    let log = watch_stderr();
    assert!(log.contains("reconnected to"), "{log}");
}

#[test]
fn watch_and_publish_refuse_bad_arguments_with_one_error_line() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let port = free_port();
    let url = format!("mqtt://127.0.0.1:{port}");
    ok(d, &["simulate", "-o", "m.mcap", "--duration-s", "0.2"]);
    let cases: [(&[&str], &str); 6] = [
        (&["watch", "--shard", "2/2"], "shard"),
        (&["watch", "--topic", "plant/#"], "plant/#"),
        (&["watch", "--broker", "mqtts://h"], "TLS"),
        (&["watch", "--models", "nope"], "nope"),
        (
            &["publish", "m.mcap", "--topic", "p/m/c", "--speed", "fast"],
            "fast",
        ),
        (
            &["publish", "m.mcap", "--topic", "p/m/c", "--broker", &url],
            "127.0.0.1",
        ),
    ];
    for (args, needle) in cases {
        let out = motordiag(d, args);
        assert!(!out.status.success(), "{args:?}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains(needle), "{args:?}: {err}");
        if !args.contains(&"fast") {
            assert_eq!(
                err.lines().filter(|l| l.starts_with("error:")).count(),
                1,
                "{err}"
            );
        }
    }
}
