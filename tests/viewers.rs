//! What the viewers our users live in make of a run, checked with their own
//! third-party clients (Python, in the venv `.ci/run` makes):
//! - `run --ros2` seen from the ROS 2 side: a zenoh-python session on the ROS
//!   side's router (a `uavca-world router` standing in for rmw_zenohd,
//!   loopback, a free port, multicast off) records every sample on the run's
//!   ROS keys and every liveliness token, and `rosbags` decodes the CDR
//!   payloads: each vehicle's PoseStamped and Odometry equal `trajectory.csv`
//!   row by row, the events equal `events.csv`, every sample carries
//!   rmw_zenoh's 33-byte attachment with consecutive sequence numbers and one
//!   GID per publisher, and every data key has the publisher token rmw_zenoh
//!   would declare for it;
//! - `--mcap-profile ros2` read by `mcap-ros2-support`;
//! - the default Foxglove log decoded by `foxglove-schemas-protobuf`.

use serde_json::Value;
use std::collections::BTreeMap;
use std::io::{BufRead, BufReader, Read, Write};
use std::process::{Child, ChildStdin, Command, Stdio};
use std::time::Duration;
use uavca_common::model::dynamics::Kinematics;
use uavca_common::record::ros2::msgs::Time;
use uavca_common::record::rows::read_trajectory_csv;
use uavca_tests::*;

const T: Duration = Duration::from_secs(60);

/// The Python listener, killed and reaped when dropped.
struct Listener {
    child: Child,
    stdin: Option<ChildStdin>,
    out: std::sync::mpsc::Receiver<String>,
}

impl Listener {
    fn start(python: &std::path::Path, endpoint: &str) -> Listener {
        let mut child = Command::new(python)
            .arg(repo("tests/python/ros2_listen.py"))
            .args([endpoint, "0"])
            .stdin(Stdio::piped())
            .stdout(Stdio::piped())
            .stderr(Stdio::inherit())
            .spawn()
            .expect("starting the Python listener");
        let stdin = child.stdin.take();
        let mut stdout = BufReader::new(child.stdout.take().unwrap());
        let (tx, out) = std::sync::mpsc::channel();
        std::thread::spawn(move || {
            let mut line = String::new();
            let _ = stdout.read_line(&mut line);
            let _ = tx.send(line);
            let mut rest = String::new();
            let _ = stdout.read_to_string(&mut rest);
            let _ = tx.send(rest);
        });
        let ready = out.recv_timeout(T).expect("the listener starts");
        assert_eq!(ready.trim(), "ready", "the listener did not start: {ready}");
        Listener { child, stdin, out }
    }

    /// Tells the listener to stop, and returns what it recorded.
    fn finish(mut self) -> Value {
        let mut stdin = self.stdin.take().unwrap();
        let _ = stdin.flush();
        drop(stdin);
        let json = self.out.recv_timeout(T).expect("the listener reports");
        serde_json::from_str(&json).unwrap_or_else(|e| panic!("the listener's report: {e}: {json}"))
    }
}

impl Drop for Listener {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

fn world() -> Command {
    Command::new(bin("uavca-world"))
}

/// The topic and vehicle id of a data key `0/uavca/<run>/vehicle_<id>/<topic>/<type>/<hash>`.
fn vehicle_of(key: &str) -> Option<(u32, &str)> {
    let parts: Vec<&str> = key.split('/').collect();
    Some((parts.get(3)?.strip_prefix("vehicle_")?.parse().ok()?, parts.get(4)?))
}

fn f(v: &Value) -> f64 {
    v.as_f64().unwrap()
}

/// Equal to within a few ulps: serde_json reads a float to within one (exactly
/// only with its `float_roundtrip` feature), and libm's fused `sin_cos` and
/// its `cos` may differ in the last bit.
fn near(a: f64, b: f64) -> bool {
    (a - b).abs() <= 4.0 * f64::EPSILON * a.abs().max(b.abs()).max(1e-300)
}

#[test]
fn ros2_clients_decode_the_run_as_flown() {
    let Some(python) = python_client("ros2_clients_decode_the_run_as_flown") else { return };
    let dir = tmp("ros2");
    let ep = free_endpoint();
    let mut router = Proc::start(world().args(["router", "--listen", &ep, "--for", "120"]));
    router.wait_line("zenoh router listening", T);
    let listener = Listener::start(&python, &ep);
    let o = output_within(
        world()
            .arg("run")
            .arg(repo("scenarios/paper-5.2.toml"))
            .args(["--set", "sim.duration=1.0", "--ros2", "--ros2-router", &ep, "--out"])
            .arg(dir.join("run")),
        T,
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let seen = listener.finish();
    let rows = read_trajectory_csv(&read(&dir.join("run"), "trajectory.csv")).unwrap();
    let samples = seen["samples"].as_array().unwrap();

    // Per publisher (key): samples in order; sequence numbers 1, 2, ...; one GID.
    let mut by_key: BTreeMap<&str, Vec<&Value>> = BTreeMap::new();
    for s in samples {
        by_key.entry(s["key"].as_str().unwrap()).or_default().push(s);
    }
    let mut gids = std::collections::BTreeSet::new();
    for (key, list) in &by_key {
        let attachments: Vec<Vec<u8>> = list.iter().map(|s| hex(s["attachment"].as_str().unwrap())).collect();
        for (i, (s, a)) in list.iter().zip(&attachments).enumerate() {
            assert_eq!(s["header"], "00010000", "{key}: the CDR little-endian header");
            assert_eq!(a.len(), 33, "{key}: attachment of {} bytes", a.len());
            assert_eq!(i64::from_le_bytes(a[..8].try_into().unwrap()), i as i64 + 1, "{key}: sequence number");
            assert!(i64::from_le_bytes(a[8..16].try_into().unwrap()) > 1_700_000_000_000_000_000, "{key}: source time");
            assert_eq!(a[16], 0x10, "{key}: the GID's length byte");
            assert_eq!(a[17..], attachments[0][17..], "{key}: one GID per publisher");
        }
        gids.insert(attachments[0][17..].to_vec());
    }
    assert_eq!(gids.len(), by_key.len(), "each publisher its own GID");

    // Poses and odometry equal the trajectory, row by row.
    let mut flown: BTreeMap<(u32, &str), usize> = BTreeMap::new();
    for s in samples {
        let Some((id, topic)) = vehicle_of(s["key"].as_str().unwrap()) else { continue };
        let n = flown.entry((id, topic)).or_default();
        let row = rows.iter().filter(|r| r.id == id).nth(*n).expect("no more samples than rows");
        *n += 1;
        let Kinematics { x, y, psi, v } = row.kin;
        let stamp = Time::from_seconds(row.t);
        assert_eq!(
            [s["stamp"][0].as_i64().unwrap(), s["stamp"][1].as_i64().unwrap()],
            [stamp.sec as i64, stamp.nanosec as i64]
        );
        assert_eq!(s["frame_id"], "map");
        let p = [f(&s["position"][0]), f(&s["position"][1]), f(&s["position"][2])];
        assert!(
            near(p[0], x) && near(p[1], y) && p[2] == 0.0,
            "{id} {topic} tick {}: {p:?} against ({x}, {y})",
            row.tick
        );
        let (qz, qw) = (psi / 2.0).sin_cos();
        let (z, w) = (f(&s["orientation"][2]), f(&s["orientation"][3]));
        assert!(near(z, qz) && near(w, qw), "{id} {topic} tick {}: ({z}, {w})", row.tick);
        if topic == "odom" {
            assert_eq!(s["child_frame_id"], format!("vehicle_{id}"));
            assert!(near(f(&s["linear"][0]), v) && near(f(&s["angular_z"]), row.omega), "{id} tick {}", row.tick);
        }
    }
    let ids: std::collections::BTreeSet<u32> = rows.iter().map(|r| r.id).collect();
    for &id in &ids {
        let count = rows.iter().filter(|r| r.id == id).count();
        for topic in ["pose", "odom"] {
            assert_eq!(flown.get(&(id, topic)).copied(), Some(count), "vehicle {id}'s {topic}: one sample per row");
        }
    }

    // The events, as events.csv has them.
    let events: Vec<&str> = samples.iter().filter_map(|s| s["data"].as_str()).collect();
    let csv = read(&dir.join("run"), "events.csv");
    let expected: Vec<&str> = csv.lines().skip(1).collect();
    assert!(!expected.is_empty());
    assert_eq!(events, expected);

    // The graph: the node, and a publisher token per data key, put and then removed.
    let tokens: Vec<(&str, &str)> = seen["tokens"]
        .as_array()
        .unwrap()
        .iter()
        .map(|t| (t["key"].as_str().unwrap(), t["kind"].as_str().unwrap()))
        .collect();
    let put: Vec<&str> = tokens.iter().filter(|t| t.1.ends_with("PUT")).map(|t| t.0).collect();
    let deleted = tokens.iter().filter(|t| t.1.ends_with("DELETE")).count();
    assert_eq!(deleted, put.len(), "every token goes when the run ends: {tokens:?}");
    let node: Vec<&&str> = put.iter().filter(|k| k.split('/').nth(5) == Some("NN")).collect();
    assert_eq!(node.len(), 1, "{put:?}");
    assert!(node[0].starts_with("@ros2_lv/0/") && node[0].ends_with("/0/0/NN/%/%/uavca_world"), "{}", node[0]);
    let from_tokens: std::collections::BTreeSet<String> = put
        .iter()
        .filter(|k| k.split('/').nth(5) == Some("MP"))
        .map(|k| {
            let c: Vec<&str> = k.split('/').collect();
            assert_eq!(c.len(), 13, "{k}");
            assert_eq!(&c[6..9], ["%", "%", "uavca_world"], "{k}");
            format!("0{}/{}/{}", c[9].replace('%', "/"), c[10], c[11])
        })
        .collect();
    let keys: std::collections::BTreeSet<String> = by_key.keys().map(|k| k.to_string()).collect();
    assert_eq!(from_tokens, keys, "a publisher token per data key");
    assert_eq!(keys.len(), 2 * ids.len() + 1);
    eprintln!(
        "RESULT ros2: {} samples on {} keys decoded by rosbags equal the run folder; {} tokens",
        samples.len(),
        keys.len(),
        put.len()
    );
}

fn hex(s: &str) -> Vec<u8> {
    (0..s.len()).step_by(2).map(|i| u8::from_str_radix(&s[i..i + 2], 16).unwrap()).collect()
}

#[test]
fn ros2_flags_are_checked_before_anything_starts() {
    let dir = tmp("ros2-flags");
    let o = output_within(
        world().arg("run").arg(repo("scenarios/paper-5.2.toml")).args(["--ros2", "233", "--out"]).arg(dir.join("a")),
        T,
    );
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success() && err.contains("--ros2 233") && err.contains("0 to 232"), "{err}");
    // No router on the ROS side: one line naming the endpoint, and no agent started.
    let ep = free_endpoint();
    let o = output_within(
        world()
            .arg("run")
            .arg(repo("scenarios/paper-5.2.toml"))
            .args(["--ros2", "--ros2-router", &ep, "--out"])
            .arg(dir.join("b")),
        T,
    );
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success() && err.contains(&ep) && err.contains("rmw_zenohd"), "{err}");
    assert!(!dir.join("b").join("trajectory.csv").exists());
}

#[test]
fn a_ros2_mcap_is_read_by_the_ros2_mcap_readers() {
    let Some(python) = python_client("a_ros2_mcap_is_read_by_the_ros2_mcap_readers") else { return };
    let dir = tmp("ros2-mcap");
    let o = output_within(
        world().arg("sim").arg(repo("scenarios/paper-5.2.toml")).args(["--mcap-profile", "ros2", "--out"]).arg(&dir),
        T,
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let o =
        output_within(Command::new(python).arg(repo("tests/python/read_ros2_mcap.py")).arg(dir.join("run.mcap")), T);
    assert!(o.status.success(), "the ROS 2 readers refused the file: {}", String::from_utf8_lossy(&o.stderr));
    let seen: Value = serde_json::from_slice(&o.stdout).unwrap();
    let rows = read_trajectory_csv(&read(&dir, "trajectory.csv")).unwrap();
    assert_eq!(seen["profile"], "ros2");
    let channels = seen["channels"].as_object().unwrap();
    let ids: std::collections::BTreeSet<u32> = rows.iter().map(|r| r.id).collect();
    assert_eq!(channels.len(), 2 * ids.len() + 1, "{channels:?}");
    for (topic, c) in channels {
        assert_eq!(
            (&c["schema_encoding"], &c["message_encoding"]),
            (&Value::from("ros2msg"), &Value::from("cdr")),
            "{topic}"
        );
    }
    // The summary's statistics count every message: a pose and an odometry per row, a string per event.
    let csv = read(&dir, "events.csv");
    let events: Vec<&str> = csv.lines().skip(1).collect();
    assert!(!events.is_empty(), "the scenario has events to log");
    assert_eq!(seen["message_count"].as_u64().unwrap() as usize, 2 * rows.len() + events.len());
    let pose = &channels["/uavca/paper_5_2/vehicle_1/pose"];
    assert_eq!(pose["schema"], "geometry_msgs/msg/PoseStamped");
    assert_eq!(pose["count"].as_u64().unwrap() as usize, rows.iter().filter(|r| r.id == 1).count());
    // Decoded, every pose is its row's position, and the events are events.csv's lines.
    let messages = seen["messages"].as_array().unwrap();
    let mut next: BTreeMap<(u32, &str), usize> = BTreeMap::new();
    for m in messages.iter().filter(|m| m.get("xy").is_some()) {
        let key = format!("0{}", m["topic"].as_str().unwrap());
        let (id, topic) = vehicle_of(&key).unwrap();
        let topic = if topic == "pose" { "pose" } else { "odom" };
        let n = next.entry((id, topic)).or_default();
        let row = rows.iter().filter(|r| r.id == id).nth(*n).unwrap();
        *n += 1;
        assert!(near(f(&m["xy"][0]), row.kin.x) && near(f(&m["xy"][1]), row.kin.y), "{id} {topic} tick {}", row.tick);
        assert_eq!(m["log_time"].as_u64().unwrap(), (row.t * 1e9).round() as u64);
    }
    let logged: Vec<&str> = messages.iter().filter_map(|m| m["data"].as_str()).collect();
    assert_eq!(logged, events);
    eprintln!(
        "RESULT ros2 mcap: {} messages on {} channels read back by mcap-ros2-support",
        messages.len(),
        channels.len()
    );
}

#[test]
fn the_foxglove_log_decodes_with_foxgloves_own_schemas() {
    let Some(python) = python_client("the_foxglove_log_decodes_with_foxgloves_own_schemas") else { return };
    let dir = tmp("foxglove-mcap");
    let o = output_within(world().arg("sim").arg(repo("scenarios/paper-5.2.toml")).arg("--out").arg(&dir), T);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let o = output_within(
        Command::new(python).arg(repo("tests/python/read_foxglove_mcap.py")).arg(dir.join("run.mcap")),
        T,
    );
    assert!(o.status.success(), "foxglove-schemas-protobuf refused the log: {}", String::from_utf8_lossy(&o.stderr));
    let seen: Value = serde_json::from_slice(&o.stdout).unwrap();
    let channels = seen["channels"].as_object().unwrap();
    for (topic, name) in
        [("/scene", "foxglove.SceneUpdate"), ("/tf", "foxglove.FrameTransforms"), ("/events", "foxglove.Log")]
    {
        assert_eq!(channels[topic], serde_json::json!([name, "protobuf", "protobuf"]), "{topic}");
    }
    let rows = read_trajectory_csv(&read(&dir, "trajectory.csv")).unwrap();
    // Every tick's frames: each vehicle's, in the world frame, where the row has it.
    let tf = seen["tf"].as_array().unwrap();
    let ticks: std::collections::BTreeSet<u64> = rows.iter().map(|r| r.tick).collect();
    assert_eq!(tf.len(), ticks.len());
    for (frames, tick) in tf.iter().zip(&ticks) {
        for fr in frames.as_array().unwrap() {
            let id: u32 = fr[0].as_str().unwrap().strip_prefix("vehicle_").unwrap().parse().unwrap();
            let row = rows.iter().find(|r| r.tick == *tick && r.id == id).expect("a frame per row");
            assert_eq!(fr[1], "map");
            assert!(near(f(&fr[2]), row.kin.x) && near(f(&fr[3]), row.kin.y), "vehicle {id} tick {tick}: {fr}");
        }
    }
    // The scene: each vehicle's body (an arrow, R_s and R_d) locked to its frame, goals and paths in the world.
    let entities: Vec<&Value> = seen["scene"].as_array().unwrap().iter().flat_map(|u| u.as_array().unwrap()).collect();
    let ids: std::collections::BTreeSet<u32> = rows.iter().map(|r| r.id).collect();
    for id in &ids {
        let body = entities.iter().find(|e| e[0] == format!("vehicle_{id}")).expect("a body");
        assert_eq!(
            (&body[1], &body[2], &body[3]),
            (&Value::from(format!("vehicle_{id}")), &Value::from(1), &Value::from(2))
        );
        assert!(entities.iter().any(|e| e[0] == format!("goal_{id}") && e[1] == "map" && e[4] == 1));
        let last_path = entities.iter().rev().find(|e| e[0] == format!("path_{id}")).expect("a path");
        assert!(last_path[5][0].as_u64().unwrap() > 10, "the path as flown: {last_path}");
    }
    // The events, as events.csv has them, as Foxglove logs.
    let csv = read(&dir, "events.csv");
    let logged: Vec<&str> = seen["log"].as_array().unwrap().iter().map(|l| l[1].as_str().unwrap()).collect();
    assert_eq!(logged, csv.lines().skip(1).collect::<Vec<_>>());
    eprintln!(
        "RESULT foxglove mcap: {} frame messages, {} scene entities, {} log lines decoded",
        tf.len(),
        entities.len(),
        logged.len()
    );
}

/// The panel ids the layout tree places, depth first.
fn placed(node: &Value, into: &mut Vec<String>) {
    match node {
        Value::String(id) => into.push(id.clone()),
        Value::Object(split) => {
            placed(&split["first"], into);
            placed(&split["second"], into);
        }
        other => panic!("not a layout node: {other}"),
    }
}

#[test]
fn the_shipped_foxglove_layout_opens_on_the_logs_topics() {
    let layout: Value =
        serde_json::from_str(&std::fs::read_to_string(repo("docs/foxglove-layout.json")).unwrap()).unwrap();
    let config = layout["configById"].as_object().unwrap();
    let mut ids = Vec::new();
    placed(&layout["layout"], &mut ids);
    let mut configured: Vec<String> = config.keys().cloned().collect();
    ids.sort();
    configured.sort();
    assert_eq!(ids, configured, "every panel placed once, and only configured ones");
    // Every topic a panel reads is one the log of the paper's scenario has, and every plotted field is in its schema.
    let dir = tmp("layout");
    let o = output_within(world().arg("sim").arg(repo("scenarios/paper-5.2.toml")).arg("--out").arg(&dir), T);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let bytes = std::fs::read(dir.join("run.mcap")).unwrap();
    let mut schemas: BTreeMap<String, String> = BTreeMap::new();
    for m in mcap::MessageStream::new(&bytes).unwrap() {
        let m = m.unwrap();
        let s = m.channel.schema.as_ref().unwrap();
        schemas.insert(m.channel.topic.clone(), String::from_utf8_lossy(&s.data).into_owned());
    }
    let mut read = vec![config["RosOut!events"]["topicToRender"].as_str().unwrap().to_string()];
    read.extend(config["3D!swarm"]["topics"].as_object().unwrap().keys().cloned());
    for (id, panel) in config.iter().filter(|(id, _)| id.starts_with("Plot!")) {
        for path in panel["paths"].as_array().unwrap() {
            let (topic, field) = path["value"].as_str().unwrap().split_once('.').unwrap();
            assert!(schemas.get(topic).is_some_and(|s| s.contains(&format!("\"{field}\""))), "{id}: {topic}.{field}");
            read.push(topic.to_string());
        }
    }
    for topic in read {
        assert!(
            schemas.contains_key(&topic),
            "the layout reads {topic}, which the log does not have: {:?}",
            schemas.keys()
        );
    }
}

#[test]
fn a_large_fleets_plots_follow_the_frames_stride_and_keep_every_mode_change() {
    // 400 vehicles: frames and state plots every ceil(400 / 200) = 2 ticks.
    let dir = tmp("thin");
    let scenario = dir.join("c400.toml");
    let o = output_within(world().args(["gen", "circle", "-n", "400", "--radius", "100"]), T);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    std::fs::write(&scenario, &o.stdout).unwrap();
    let out = dir.join("run");
    let o = output_within(world().arg("sim").arg(&scenario).args(["--set", "sim.duration=1.2", "--out"]).arg(&out), T);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let bytes = std::fs::read(out.join("run.mcap")).unwrap();
    let (mut tf, mut states, mut modes) = (0, BTreeMap::<String, Vec<u64>>::new(), Vec::new());
    for m in mcap::MessageStream::new(&bytes).unwrap() {
        let m = m.unwrap();
        let topic = m.channel.topic.as_str();
        if topic == "/tf" {
            tf += 1;
        } else if let Some(id) = topic.strip_prefix("/vehicle/").and_then(|t| t.strip_suffix("/state")) {
            states.entry(id.to_string()).or_default().push(m.log_time);
        } else if let Some(id) = topic.strip_prefix("/vehicle/").and_then(|t| t.strip_suffix("/mode")) {
            modes.push((id.to_string(), m.log_time));
        }
    }
    assert_eq!(tf, 60, "120 ticks, frames every second tick");
    assert_eq!(states.len(), 400);
    assert!(!modes.is_empty(), "the circle is tight enough for modes to change");
    for (id, at) in &modes {
        assert!(states[id].contains(at), "vehicle {id}'s mode changed at {at} ns without a state message there");
    }
    for (id, times) in &states {
        let changes = modes.iter().filter(|(m, _)| m == id).count();
        assert!(times.len() >= 60 && times.len() <= 60 + changes, "vehicle {id}: {} state messages", times.len());
    }
}

/// The port of a free loopback endpoint.
fn free_port() -> u16 {
    free_endpoint().rsplit(':').next().unwrap().parse().unwrap()
}

#[test]
fn a_live_view_streams_the_scene_while_the_run_flies() {
    let Some(python) = python_client("a_live_view_streams_the_scene_while_the_run_flies") else { return };
    let dir = tmp("live");
    let addr = format!("127.0.0.1:{}", free_port());
    let mut w = Proc::start(
        world()
            .arg("run")
            .arg(repo("scenarios/paper-5.2.toml"))
            .args(["--set", "sim.clock=\"realtime\"", "--set", "sim.duration=4.0", "--live", &addr, "--out"])
            .arg(&dir),
    );
    w.wait_line("live view", T);
    let o = output_within(
        Command::new(python).arg(repo("tests/python/live_view.py")).args([&format!("ws://{addr}"), "8"]),
        T,
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let seen: Value = serde_json::from_slice(&o.stdout).unwrap();
    let (status, out) = w.wait_exit(T);
    assert!(status.success(), "{out}");
    assert!(seen.get("timeout").is_none(), "no scene and frames within 8 s: {seen}");
    let topics: Vec<(String, String)> = seen["topics"]
        .as_array()
        .unwrap()
        .iter()
        .map(|t| (t[0].as_str().unwrap().to_string(), t[1].as_str().unwrap().to_string()))
        .collect();
    for want in [("/scene", "foxglove.SceneUpdate"), ("/tf", "foxglove.FrameTransforms"), ("/events", "foxglove.Log")] {
        assert!(topics.contains(&(want.0.to_string(), want.1.to_string())), "advertised: {topics:?}");
    }
    // Decoded while the run flew: every vehicle's frame, and a scene update.
    let frames = &seen["tf"][0][1];
    assert_eq!(frames, &serde_json::json!(["vehicle_0", "vehicle_1", "vehicle_2"]));
    assert!(seen["scene"].as_array().is_some_and(|s| !s.is_empty()));
    // The viewer kept up: every message queued for it was sent.
    let counts = &summary(&dir)["live_view"];
    assert_eq!(counts["viewers"], 1, "{counts}");
    assert!(counts["queued"].as_u64().is_some_and(|q| q > 0), "{counts}");
    assert_eq!(counts["dropped"], 0, "a viewer that kept up lost messages: {counts}");
    eprintln!(
        "RESULT live: {} topics advertised, {} scene updates and {} frame messages decoded; {} messages queued, {} dropped",
        topics.len(),
        seen["scene"].as_array().unwrap().len(),
        seen["tf"].as_array().unwrap().len(),
        counts["queued"],
        counts["dropped"]
    );
}

#[test]
fn a_viewer_that_never_reads_changes_nothing() {
    let Some(python) = python_client("a_viewer_that_never_reads_changes_nothing") else { return };
    let dir = tmp("live-stalled");
    // Thirty agents for 20 s of sim time in lockstep: seconds of wall time, a run folder to compare.
    let file = dir.join("circle.toml");
    let gen = ["gen", "circle", "-n", "30", "--radius", "60", "--duration", "20", "--out"];
    let o = output_within(world().args(gen).arg(&file), T);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let o = output_within(world().arg("sim").arg(&file).arg("--out").arg(dir.join("sim")), T);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let addr = format!("127.0.0.1:{}", free_port());
    let mut w = Proc::start(world().arg("run").arg(&file).args(["--live", &addr, "--out"]).arg(dir.join("run")));
    w.wait_line("live view", T);
    // Subscribes to every channel, then never reads a byte while the run flies.
    let mut stalled = Proc::start(Command::new(python).arg(repo("tests/python/live_view.py")).args([
        &format!("ws://{addr}"),
        "120",
        "stall",
    ]));
    stalled.wait_line("stalled", T);
    let (status, out) = w.wait_exit(T);
    assert!(status.success(), "{out}");
    assert!(
        read(&dir.join("run"), "trajectory.csv") == read(&dir.join("sim"), "trajectory.csv"),
        "a stalled viewer changed the flight"
    );
    let s = summary(&dir.join("run"));
    // What it missed is counted: queued for it, and dropped oldest first past the backlog.
    let counts = &s["live_view"];
    let (queued, dropped) = (counts["queued"].as_u64().unwrap(), counts["dropped"].as_u64().unwrap());
    assert_eq!(counts["viewers"], 1, "{counts}");
    assert!(dropped > 0 && dropped < queued, "a viewer that never read: {counts}");
    assert!(out.contains(&format!("{dropped} dropped for reading too slowly")), "{out}");
    eprintln!("RESULT a viewer subscribed to every channel and never reading: run completed in {} s of wall time, trajectory equal to sim; {queued} messages queued for it, {dropped} dropped (counted in summary.json)", s["wall_seconds"]);
}
