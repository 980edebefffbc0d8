//! Motors per core: how many motors one `watch` process follows, with and without a broker.
//!
//! ```text
//! mosquitto -p 18830 &
//! cargo run --release -p motordiag-watch --example throughput -- \
//!     --broker mqtt://127.0.0.1:18830 --motors 20 --seconds 10 --rate 10000 [--broker-pid PID]
//! ```
//!
//! Each motor is a balanced 47 Hz set with 1 % negative sequence and ±0.01 A of sensor noise,
//! in 100 ms frames (f64).
//! Part A times the [`Monitor`] alone on one thread (its CPU time: decode, then decode +
//! diagnose: the windows). Part B runs [`watch`] in this process on the broker, publishes every frame (QoS 1,
//! round-robin over the motors, as fast as the broker acknowledges) and waits until every
//! window verdict has come back; it reports the wall time and the CPU time of this process
//! (watch, publisher and counting subscriber) and, with `--broker-pid`, of the broker.
//! Motors per core = simulated motor-seconds / CPU seconds.

use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::time::{Duration, Instant};

use motordiag_watch::{
    watch, Broker, Encoding, Frame, ModelArena, Monitor, MonitorConfig, TopicPattern, WatchOptions,
};
use rumqttc::{Client, Event, MqttOptions, Packet, QoS};

/// utime + stime of a process or `thread-self` (s), from /proc (Linux); 0 elsewhere.
fn cpu_s(pid: &str) -> f64 {
    let Ok(stat) = std::fs::read_to_string(format!("/proc/{pid}/stat")) else {
        return 0.0;
    };
    // Fields after the command's closing parenthesis: state is field 3, utime 14, stime 15.
    let rest = stat.rsplit_once(')').map(|(_, r)| r).unwrap_or("");
    let f: Vec<&str> = rest.split_whitespace().collect();
    let ticks = |i: usize| f.get(i).and_then(|x| x.parse::<f64>().ok()).unwrap_or(0.0);
    // Linux's USER_HZ is 100 on every common configuration.
    (ticks(11) + ticks(12)) / 100.0
}

fn arg(args: &[String], name: &str, default: &str) -> String {
    args.iter()
        .position(|a| a == name)
        .and_then(|i| args.get(i + 1))
        .cloned()
        .unwrap_or_else(|| default.to_string())
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    let url = arg(&args, "--broker", "mqtt://127.0.0.1:1883");
    let motors: usize = arg(&args, "--motors", "10").parse()?;
    let seconds: usize = arg(&args, "--seconds", "10").parse()?;
    let fs: f64 = arg(&args, "--rate", "10000").parse()?;
    let broker_pid = arg(&args, "--broker-pid", "");
    let per = (fs / 10.0).round() as usize;
    let frames_per_motor = seconds * 10;

    // The payloads, frame-major (frame k of every motor, then frame k + 1).
    let w = 2.0 * std::f64::consts::PI * 47.0 / fs;
    let third = 2.0 * std::f64::consts::PI / 3.0;
    let mut payloads: Vec<(String, Vec<u8>)> = Vec::new();
    for k in 0..frames_per_motor {
        let phase = |p: f64| -> Vec<f64> {
            (k * per..(k + 1) * per)
                .map(|i| {
                    let t = w * i as f64;
                    // Deterministic sensor noise, ±0.01 A: a noiseless signal is refused.
                    let mut x = (i as u64).wrapping_mul(0x9e37_79b9_7f4a_7c15) ^ (p as u64 + 1);
                    x ^= x >> 31;
                    x = x.wrapping_mul(0xbf58_476d_1ce4_e5b9);
                    x ^= x >> 29;
                    let n = (x as f64 / u64::MAX as f64 - 0.5) * 0.02;
                    3.0 * (t - p * third).sin() + 0.03 * (t + p * third + 0.3).sin() + n
                })
                .collect()
        };
        let payload = Frame {
            sample_rate_hz: fs,
            t0_ns: (k as f64 * per as f64 * 1e9 / fs).round() as u64,
            seq: k as u64,
            ia: phase(0.0),
            ib: phase(1.0),
            ic: phase(2.0),
            voltages: None,
        }
        .encode(Encoding::BinaryF64)?;
        for m in 0..motors {
            payloads.push((format!("plant/m{m}/currents"), payload.clone()));
        }
    }
    let motor_s = (motors * seconds) as f64;
    let bytes: usize = payloads.iter().map(|(_, p)| p.len()).sum();
    println!(
        "{motors} motors x {seconds} s at {fs} Hz: {} frames, {:.1} MB",
        payloads.len(),
        bytes as f64 / 1e6
    );

    // Part A: the monitor alone, this thread.
    // CPU time of this thread: the machine may be shared, the wall time is not the cost.
    let c = cpu_s("thread-self");
    for (_, p) in &payloads {
        std::hint::black_box(Frame::decode(p)?);
    }
    let decode_s = cpu_s("thread-self") - c;
    let arena = ModelArena::new();
    let pattern = TopicPattern::parse("plant/+/currents")?;
    let mut mon = Monitor::new(MonitorConfig::new(pattern.clone()), &arena, Instant::now())?;
    let mut out = Vec::new();
    let c = cpu_s("thread-self");
    for (topic, p) in &payloads {
        mon.handle(topic, p, Instant::now(), &mut out)?;
        out.clear();
    }
    let monitor_s = cpu_s("thread-self") - c;
    let windows = mon.status(Instant::now()).windows;
    println!(
        "A. no broker, one thread, CPU time: decode {:.3} s ({:.0} motors per core), decode + diagnose {:.3} s for {windows} windows ({:.0} motors per core, {:.2} ms per window)",
        decode_s,
        motor_s / decode_s,
        monitor_s,
        motor_s / monitor_s,
        monitor_s * 1e3 / windows as f64
    );

    // Part B: through the broker.
    let broker = Broker::parse(&url)?;
    let mut opts = WatchOptions::new(broker.clone());
    opts.client_id = "throughput-watch".into();
    opts.status_topic = "motordiag/throughput/status".into();
    opts.queue = payloads.len() + 16;
    let mut mon = Monitor::new(MonitorConfig::new(pattern), &arena, Instant::now())?;
    let stop = AtomicBool::new(false);
    let received = AtomicU64::new(0);
    let expected = windows;
    let me = std::process::id().to_string();
    // The monitor borrows this thread's arena: the watch runs here, the gateway and the
    // dashboard in threads.
    let result = std::thread::scope(|s| {
        let stop = &stop;
        let received = &received;
        let (me, broker_pid, broker, payloads) = (&me, &broker_pid, &broker, &payloads);
        let driver = s.spawn(move || -> Result<(f64, f64, f64), String> {
            // The counting subscriber (a dashboard).
            let mut so = MqttOptions::new("throughput-dash", broker.host.clone(), broker.port);
            so.set_max_packet_size(1 << 24, 1 << 24);
            let (sub, mut sconn) = Client::new(so, 100);
            let sub_end = sub.clone();
            let subscribed = AtomicBool::new(false);
            std::thread::scope(|s2| {
                let subscribed = &subscribed;
                s2.spawn(move || {
                    for ev in sconn.iter() {
                        match ev {
                            Ok(Event::Incoming(Packet::ConnAck(_))) => {
                                let _ =
                                    sub.try_subscribe("plant/+/verdict/window", QoS::AtLeastOnce);
                            }
                            Ok(Event::Incoming(Packet::SubAck(_))) => {
                                subscribed.store(true, Ordering::SeqCst)
                            }
                            Ok(Event::Incoming(Packet::Publish(_))) => {
                                received.fetch_add(1, Ordering::SeqCst);
                            }
                            Ok(_) => {}
                            Err(_) => break,
                        }
                        if stop.load(Ordering::SeqCst) {
                            break;
                        }
                    }
                });
                let ready = Instant::now() + Duration::from_secs(30);
                while !subscribed.load(Ordering::SeqCst) {
                    if Instant::now() > ready {
                        stop.store(true, Ordering::SeqCst);
                        return Err("the dashboard did not subscribe".to_string());
                    }
                    std::thread::sleep(Duration::from_millis(10));
                }
                // Let the watch subscribe too.
                std::thread::sleep(Duration::from_millis(500));
                let mut po =
                    MqttOptions::new("throughput-gateway", broker.host.clone(), broker.port);
                po.set_max_packet_size(1 << 24, 1 << 24);
                let (publ, mut pconn) = Client::new(po, 256);
                s2.spawn(move || {
                    for ev in pconn.iter() {
                        if ev.is_err() || stop.load(Ordering::SeqCst) {
                            break;
                        }
                    }
                });
                let cpu0 = cpu_s(me);
                let bcpu0 = cpu_s(broker_pid);
                let t = Instant::now();
                for (topic, p) in payloads {
                    if let Err(e) = publ.publish(topic.clone(), QoS::AtLeastOnce, false, p.clone())
                    {
                        stop.store(true, Ordering::SeqCst);
                        return Err(e.to_string());
                    }
                }
                let deadline = Instant::now() + Duration::from_secs(600);
                while received.load(Ordering::SeqCst) < expected && Instant::now() < deadline {
                    std::thread::sleep(Duration::from_millis(2));
                }
                let wall = t.elapsed().as_secs_f64();
                let cpu = cpu_s(me) - cpu0;
                let bcpu = cpu_s(broker_pid) - bcpu0;
                stop.store(true, Ordering::SeqCst);
                let _ = publ.try_disconnect();
                let _ = sub_end.try_disconnect();
                Ok((wall, cpu, bcpu))
            })
        });
        let watched = watch(&mut mon, &opts, stop, |_| {});
        let timed = driver.join().map_err(|_| "the driver panicked".to_string());
        watched.map_err(|e| e.to_string())?;
        timed?
    });
    let (wall, cpu, bcpu) = result?;
    println!(
        "B. through the broker: {} of {expected} windows back in {wall:.2} s wall ({:.0} motors in real time); this process {cpu:.2} s CPU ({:.0} motors per core){}",
        received.load(Ordering::SeqCst),
        motor_s / wall,
        motor_s / cpu.max(1e-9),
        if broker_pid.is_empty() {
            String::new()
        } else {
            format!(", the broker {bcpu:.2} s CPU ({:.0} motors per broker core)", motor_s / bcpu.max(1e-9))
        }
    );
    Ok(())
}
