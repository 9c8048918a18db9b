//! `pa-graph run --live --realtime`: a WebSocket client on the loopback receives the declared
//! channels over the Foxglove WebSocket protocol while the run goes (bounded in time), and the
//! run reports its tick lateness.

use serde_json::{json, Value};
use std::io::{BufRead, BufReader};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};
use tungstenite::client::IntoClientRequest;
use tungstenite::Message;

#[test]
fn a_websocket_client_receives_the_declared_channels_live() {
    let dir = tempfile::tempdir().unwrap();
    let wipe = concat!(env!("CARGO_MANIFEST_DIR"), "/diagrams/wipe.yaml");
    let mut child = Command::new(env!("CARGO_BIN_EXE_pa-graph"))
        .args(["run", wipe, "--duration", "4", "--realtime", "--live", "127.0.0.1:0", "--json"])
        .args(["--out", dir.path().to_str().unwrap()])
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut stderr = BufReader::new(child.stderr.take().unwrap());
    let mut line = String::new();
    stderr.read_line(&mut line).unwrap();
    let url = line.trim().rsplit(' ').next().unwrap().to_string();
    assert!(url.starts_with("ws://127.0.0.1:"), "bound to the loopback: {line}");

    let mut request = url.as_str().into_client_request().unwrap();
    request.headers_mut().insert("Sec-WebSocket-Protocol", "foxglove.sdk.v1".parse().unwrap());
    let stream = std::net::TcpStream::connect(url.trim_start_matches("ws://")).unwrap();
    stream.set_read_timeout(Some(Duration::from_secs(1))).unwrap();
    let (mut ws, _) = tungstenite::client(request, stream).unwrap();

    let deadline = Instant::now() + Duration::from_secs(30);
    let mut channels = std::collections::BTreeMap::new();
    let mut received: std::collections::BTreeMap<u32, Vec<Value>> = Default::default();
    let mut subscribed = false;
    while Instant::now() < deadline && received.values().filter(|v| v.len() >= 5).count() < 2 {
        let msg = match ws.read() {
            Ok(m) => m,
            Err(tungstenite::Error::Io(e))
                if e.kind() == std::io::ErrorKind::WouldBlock || e.kind() == std::io::ErrorKind::TimedOut =>
            {
                continue
            }
            Err(e) => panic!("websocket: {e}"),
        };
        match msg {
            Message::Text(t) => {
                let v: Value = serde_json::from_str(&t).unwrap();
                if v["op"] == "advertise" {
                    for c in v["channels"].as_array().unwrap() {
                        channels
                            .insert(c["topic"].as_str().unwrap().to_string(), (c["id"].as_u64().unwrap(), c.clone()));
                    }
                }
                if !subscribed && channels.contains_key("/robot/p") && channels.contains_key("/tf") {
                    let subs = json!({"op": "subscribe", "subscriptions": [
                        {"id": 1, "channelId": channels["/robot/p"].0}, {"id": 2, "channelId": channels["/tf"].0}]});
                    ws.send(Message::Text(subs.to_string().into())).unwrap();
                    subscribed = true;
                }
            }
            Message::Binary(b) => {
                assert_eq!(b[0], 1, "a message data frame");
                let sub = u32::from_le_bytes(b[1..5].try_into().unwrap());
                received.entry(sub).or_default().push(serde_json::from_slice(&b[13..]).unwrap());
            }
            _ => {}
        }
    }
    let _ = ws.close(None);
    assert!(subscribed, "channels advertised: {:?}", channels.keys().collect::<Vec<_>>());
    assert_eq!(channels["/robot/p"].1["schemaName"], "pa_graph.vec3");
    assert_eq!(channels["/tf"].1["schemaName"], "foxglove.FrameTransform");
    let p = &received.get(&1).expect("messages of /robot/p")[0];
    assert_eq!(p["value"].as_array().unwrap().len(), 3, "{p}");
    let tf = &received.get(&2).expect("messages of /tf")[0];
    assert!(tf["child_frame_id"].is_string(), "{tf}");

    let status = child.wait().unwrap();
    let mut rest = String::new();
    std::io::Read::read_to_string(&mut stderr, &mut rest).unwrap();
    assert!(matches!(status.code(), Some(0 | 3)), "the run ended (3: a check failed): {rest}");
    assert!(rest.contains("tick lateness p50"), "{rest}");
}
