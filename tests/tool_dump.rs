//! `imc_tool dump` against an in-test TCP server on 127.0.0.1 (port 0) that
//! sends frames of the real log in uneven chunks.
#![allow(clippy::unwrap_used)]

mod tool_support;

use std::process::Stdio;
use std::time::Duration;

use tokio::io::AsyncWriteExt as _;
use tokio::net::TcpListener;
use tokio::process::Command;
use tool_support::*;

/// Serves `bytes` to the first client in chunks of 1, 2, 3... bytes, then
/// keeps the connection open for `linger` (or closes at once).
async fn serve(bytes: Vec<u8>, linger: Duration) -> (String, tokio::task::JoinHandle<()>) {
    let listener = TcpListener::bind("127.0.0.1:0").await.unwrap();
    let url = format!("tcp://{}", listener.local_addr().unwrap());
    let task = tokio::spawn(async move {
        let (mut socket, _) = listener.accept().await.unwrap();
        let (mut at, mut size) = (0, 1);
        while at < bytes.len() {
            let end = (at + size).min(bytes.len());
            if socket.write_all(&bytes[at..end]).await.is_err() {
                return;
            }
            at = end;
            size = size % 997 + 1;
        }
        tokio::time::sleep(linger).await;
    });
    (url, task)
}

async fn dump(args: &[&str]) -> std::process::Output {
    let child = Command::new(env!("CARGO_BIN_EXE_imc_tool"))
        .arg("dump")
        .args(args)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .kill_on_drop(true)
        .spawn()
        .unwrap();
    tokio::time::timeout(Duration::from_secs(60), child.wait_with_output())
        .await
        .expect("dump finished")
        .unwrap()
}

#[tokio::test]
async fn dump_prints_every_frame_until_the_peer_closes() {
    let frames: Vec<Vec<u8>> = frames_of(&log_bytes()).into_iter().take(300).collect();
    let (url, server) = serve(frames.concat(), Duration::ZERO).await;
    let output = dump(&[&url]).await;
    server.await.unwrap();
    assert!(
        output.status.success(),
        "{}",
        String::from_utf8_lossy(&output.stderr)
    );
    let lines = json_lines(&output.stdout);
    assert_eq!(lines.len(), 300);
    // The printed JSON encodes back to exactly what the server sent.
    assert_eq!(run_ok(&["encode"], &output.stdout), frames.concat());
    let tally = String::from_utf8_lossy(&output.stderr);
    assert!(tally.contains("300 packets"), "{tally}");
}

#[tokio::test]
async fn dump_stops_after_count_or_duration() {
    let frames = frames_of(&log_bytes());
    let piece: Vec<u8> = frames[..200].concat();
    let (url, _server) = serve(piece.clone(), Duration::from_secs(30)).await;
    let output = dump(&["--summary", "--count", "5", &url]).await;
    assert!(output.status.success());
    let text = String::from_utf8(output.stdout).unwrap();
    assert_eq!(text.lines().count(), 5, "{text}");

    // The server stays silent after its frames: --duration ends the dump.
    let (url, _server) = serve(piece, Duration::from_secs(30)).await;
    let started = std::time::Instant::now();
    let output = dump(&["-q", "--duration", "1.5", &url]).await;
    assert!(output.status.success());
    assert!(started.elapsed() < Duration::from_secs(20));
    assert_eq!(json_lines(&output.stdout).len(), 200);
}

#[tokio::test]
async fn dump_reports_bad_urls_and_refused_connections() {
    let output = dump(&["ws://127.0.0.1:1"]).await;
    assert_eq!(output.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&output.stderr).contains("unsupported URL"));
    // Our UDP identity must be a CCU address.
    let output = dump(&["--imc-id", "0x0001", "udp://127.0.0.1:6002"]).await;
    assert_eq!(output.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&output.stderr).contains("own_imc_id"));
    // A port nobody listens on (bound, then released).
    let port = {
        let l = std::net::TcpListener::bind("127.0.0.1:0").unwrap();
        l.local_addr().unwrap().port()
    };
    let output = dump(&[&format!("tcp://127.0.0.1:{port}")]).await;
    assert_eq!(output.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&output.stderr).contains("cannot connect"));
}

#[tokio::test]
async fn dump_joins_a_udp_transport_through_the_link() {
    // A fake vehicle UDP transport: answers the first datagram it gets (our
    // Heartbeat) with frames of the real log, one per datagram.
    let vehicle = tokio::net::UdpSocket::bind("127.0.0.1:0").await.unwrap();
    let url = format!("udp://{}?discovery=none", vehicle.local_addr().unwrap());
    let frames: Vec<Vec<u8>> = frames_of(&log_bytes())
        .into_iter()
        .filter(|f| u16::from_le_bytes([f[14], f[15]]) == 0x00D1)
        .take(40)
        .collect();
    let sent = frames.clone();
    let server = tokio::spawn(async move {
        let mut buf = [0u8; 2048];
        let (n, peer) = vehicle.recv_from(&mut buf).await.unwrap();
        assert!(n >= 22, "an IMC frame from the tool");
        for f in &sent {
            vehicle.send_to(f, peer).await.unwrap();
            tokio::time::sleep(Duration::from_millis(2)).await;
        }
        buf[..n].to_vec()
    });
    let output = dump(&[
        "--count",
        "40",
        "--duration",
        "20",
        "--imc-id",
        "0x4101",
        &url,
    ])
    .await;
    assert!(
        output.status.success(),
        "{}",
        String::from_utf8_lossy(&output.stderr)
    );
    let first = server.await.unwrap();
    let hello = json_lines(&run_ok(&["decode", "-q"], &first)).remove(0);
    assert_eq!(hello["src"], 0x4101, "{hello}");
    let lines = json_lines(&output.stdout);
    assert_eq!(lines.len(), 40);
    assert_eq!(run_ok(&["encode"], &output.stdout), frames.concat());
}
