//! More simulators on one host than there are discovery ports (DUNE's five,
//! 30100-30104): the ones that find none free keep running without a discovery
//! listener, say so in their startup line, still serve TCP and still send their
//! Announces, and one `imc_bridge` connects to all seven.
//!
//! The test gives the simulators five ports of its own (`--discovery-ports`),
//! never the real ones, and holds one of them itself, as another process would.
#![allow(clippy::unwrap_used)]

mod dds_domain;

use std::collections::{BTreeMap, BTreeSet};
use std::io::{BufRead, BufReader, Read};
use std::net::{TcpStream, UdpSocket};
use std::process::{Child, Command, Stdio};
use std::sync::mpsc;
use std::time::{Duration, Instant};

use imc_ros2::imc::{Message, StreamDecoder, decode_datagram};

const SIMS: u16 = 7;

/// Kills the processes it holds when the test ends, however it ends.
struct Procs(Vec<Child>);

impl Drop for Procs {
    fn drop(&mut self) {
        for c in &mut self.0 {
            let _ = c.kill();
            let _ = c.wait();
        }
    }
}

/// Five UDP ports free a moment ago (the OS's ephemeral range).
fn five_ports() -> Vec<u16> {
    let sockets: Vec<UdpSocket> = (0..5)
        .map(|_| UdpSocket::bind("127.0.0.1:0").unwrap())
        .collect();
    sockets
        .iter()
        .map(|s| s.local_addr().unwrap().port())
        .collect()
}

#[test]
fn seven_simulators_on_five_discovery_ports_all_serve_a_bridge() {
    let ports = five_ports();
    // The test holds the first port itself (another program on the host) and
    // listens there for the simulators' Announces.
    let held = UdpSocket::bind(("127.0.0.1", ports[0])).unwrap();
    held.set_read_timeout(Some(Duration::from_millis(200)))
        .unwrap();
    let list = ports
        .iter()
        .map(u16::to_string)
        .collect::<Vec<_>>()
        .join(",");
    let mut procs = Procs(Vec::new());
    let mut tcp = BTreeMap::new();
    let mut off = BTreeSet::new();
    for i in 1..=SIMS {
        let imc_id = format!("0x{:04X}", 0x00E0 + i);
        let mut child = Command::new(env!("CARGO_BIN_EXE_lauv_sim"))
            .args(["--name", &format!("lauv-sim-{i}"), "--imc-id", &imc_id])
            .args(["--tcp-port", "0", "--udp-port", "0", "--boot-time", "0.2"])
            .args(["--discovery-ports", &list])
            .env("RUST_LOG", "warn")
            .stdout(Stdio::piped())
            .stderr(Stdio::null())
            .spawn()
            .unwrap();
        let stdout = child.stdout.take().unwrap();
        procs.0.push(child);
        let mut line = String::new();
        BufReader::new(stdout).read_line(&mut line).unwrap();
        // "lauv-sim-i (IMC 0x00E1): tcp://127.0.0.1:PORT  udp: ...  discovery: ..."
        let addr = line
            .split("tcp://")
            .nth(1)
            .and_then(|s| s.split_whitespace().next())
            .unwrap_or_else(|| panic!("no tcp address in {line:?}"))
            .to_owned();
        tcp.insert(i, addr);
        let discovery = line.split("discovery: ").nth(1).unwrap().trim();
        if discovery.starts_with("off") {
            assert!(
                discovery.contains("no free port") && discovery.contains(&list),
                "{line}"
            );
            off.insert(0x00E0 + i);
        } else {
            let port: u16 = discovery.rsplit(':').next().unwrap().parse().unwrap();
            assert!(ports[1..].contains(&port), "{line}");
        }
    }
    // Four ports were left for seven simulators (fewer if some other program
    // took one of them meanwhile): at least three run without discovery.
    assert!(off.len() >= 3, "{off:?}");

    // Their Announces still go out (to every discovery port, the held one too).
    let mut heard = BTreeSet::new();
    let mut buf = [0u8; 65_536];
    let end = Instant::now() + Duration::from_secs(20);
    while Instant::now() < end && !off.is_subset(&heard) {
        if let Ok(n) = held.recv(&mut buf)
            && let Ok(p) = decode_datagram(&buf[..n])
            && matches!(p.message, Message::Announce(_))
        {
            heard.insert(p.header.src);
        }
    }
    assert!(
        off.is_subset(&heard),
        "announces from {heard:x?}, off: {off:x?}"
    );

    // One bridge, seven TCP links: each comes up.
    let dir = tempfile::tempdir().unwrap();
    let mut yaml = String::from("dds:\n  localhost_only: true\nvehicles:\n");
    for (i, addr) in &tcp {
        yaml.push_str(&format!(
            "  - name: lauv_{i}\n    link: tcp://{addr}\n    bridge_imc_id: {}\n",
            0x4000 + i
        ));
    }
    let file = dir.path().join("vehicles.yaml");
    std::fs::write(&file, yaml).unwrap();
    let domain = dds_domain::lease().to_string();
    let mut bridge = Command::new(env!("CARGO_BIN_EXE_imc_bridge"))
        .arg("--vehicles")
        .arg(&file)
        .args(["--localhost", "--domain-id", &domain])
        .env("RUST_LOG", "info")
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let stderr = bridge.stderr.take().unwrap();
    procs.0.push(bridge);
    let (tx, rx) = mpsc::channel();
    std::thread::spawn(move || {
        for line in BufReader::new(stderr).lines() {
            let Ok(line) = line else { break };
            if tx.send(line).is_err() {
                break;
            }
        }
    });
    // The link logs "link: session N started url=tcp://ADDR" once connected.
    let mut connected = BTreeSet::new();
    let end = Instant::now() + Duration::from_secs(90);
    while connected.len() < usize::from(SIMS) && Instant::now() < end {
        let Ok(line) = rx.recv_timeout(Duration::from_millis(500)) else {
            continue;
        };
        if line.contains("session")
            && line.contains("started")
            && let Some((&i, _)) = tcp
                .iter()
                .find(|(_, addr)| line.contains(&format!("tcp://{addr}")))
        {
            connected.insert(i);
        }
    }
    assert_eq!(
        connected.len(),
        usize::from(SIMS),
        "connected: {connected:?}"
    );

    // And every simulator, with or without discovery, streams its state over TCP.
    for (i, addr) in &tcp {
        let mut stream = TcpStream::connect(addr).unwrap();
        stream
            .set_read_timeout(Some(Duration::from_millis(200)))
            .unwrap();
        let mut decoder = StreamDecoder::new();
        let mut buf = [0u8; 4096];
        let mut states = 0;
        let end = Instant::now() + Duration::from_secs(20);
        while states < 3 && Instant::now() < end {
            if let Ok(n) = stream.read(&mut buf) {
                decoder.push(&buf[..n]);
            }
            while let Some(Ok(p)) = decoder.next_packet() {
                if p.header.src == 0x00E0 + i && matches!(p.message, Message::EstimatedState(_)) {
                    states += 1;
                }
            }
        }
        assert!(
            states >= 3,
            "lauv-sim-{i}: {states} EstimatedState over TCP"
        );
    }
}

#[test]
fn help_says_what_happens_without_a_free_discovery_port() {
    let out = Command::new(env!("CARGO_BIN_EXE_lauv_sim"))
        .arg("--help")
        .output()
        .unwrap();
    let help = String::from_utf8_lossy(&out.stdout);
    assert!(
        help.contains("discovery: off") && help.contains("--discovery-ports"),
        "{help}"
    );
}
