//! Console test rig: a minimal HTTP/1.1 client (for the JSON API and for
//! WebDriver), a WebDriver session on Debian's chromium + chromedriver, and the
//! console server started in this process.
#![allow(dead_code, clippy::unwrap_used)]

use std::net::SocketAddr;
use std::path::Path;
use std::process::{Child, Command, Stdio};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant, SystemTime, UNIX_EPOCH};

use imc_ros2::console::auth::Access;
use imc_ros2::console::state::{ConsoleState, Projection};
use imc_ros2::console::web::{CommandQueues, PageConfig, Server};
use serde_json::{Value, json};
use tokio::io::{AsyncReadExt, AsyncWriteExt};

/// Unix time, s.
pub fn unix_now() -> f64 {
    SystemTime::now()
        .duration_since(UNIX_EPOCH)
        .map_or(0.0, |d| d.as_secs_f64())
}

/// One HTTP/1.1 request (`Connection: close`); returns (status, body).
pub async fn http(
    addr: SocketAddr,
    method: &str,
    path: &str,
    headers: &[(&str, &str)],
    body: Option<&str>,
) -> (u16, String) {
    let mut s = tokio::net::TcpStream::connect(addr).await.unwrap();
    let body = body.unwrap_or("");
    let mut req = format!(
        "{method} {path} HTTP/1.1\r\nHost: {addr}\r\nConnection: close\r\nContent-Length: {}\r\n",
        body.len()
    );
    if !body.is_empty() {
        req.push_str("Content-Type: application/json; charset=utf-8\r\n");
    }
    for (k, v) in headers {
        req.push_str(&format!("{k}: {v}\r\n"));
    }
    req.push_str("\r\n");
    req.push_str(body);
    s.write_all(req.as_bytes()).await.unwrap();
    // Read the head, then Content-Length bytes (or to the end): a server may
    // keep the connection open whatever the request said.
    let mut raw = Vec::new();
    let mut buf = [0u8; 16384];
    let head_end = loop {
        if let Some(i) = find(&raw, b"\r\n\r\n") {
            break i + 4;
        }
        let n = s.read(&mut buf).await.unwrap();
        if n == 0 {
            break raw.len();
        }
        raw.extend_from_slice(&buf[..n]);
    };
    let head = String::from_utf8_lossy(&raw[..head_end.min(raw.len())]).to_string();
    let lower = head.to_ascii_lowercase();
    let length: Option<usize> = lower
        .lines()
        .find_map(|l| l.strip_prefix("content-length:"))
        .and_then(|v| v.trim().parse().ok());
    let chunked = lower.contains("transfer-encoding: chunked");
    loop {
        let have = raw.len() - head_end.min(raw.len());
        if length.is_some_and(|l| have >= l)
            || (chunked && find(&raw[head_end.min(raw.len())..], b"0\r\n\r\n").is_some())
        {
            break;
        }
        let n = s.read(&mut buf).await.unwrap_or(0);
        if n == 0 {
            break;
        }
        raw.extend_from_slice(&buf[..n]);
    }
    let rest = String::from_utf8_lossy(&raw[head_end.min(raw.len())..]).to_string();
    let status: u16 = head
        .split_whitespace()
        .nth(1)
        .and_then(|c| c.parse().ok())
        .unwrap_or(0);
    let body = if chunked { dechunk(&rest) } else { rest };
    (status, body)
}

fn find(hay: &[u8], needle: &[u8]) -> Option<usize> {
    hay.windows(needle.len()).position(|w| w == needle)
}

fn dechunk(mut s: &str) -> String {
    let mut out = String::new();
    while let Some((len, rest)) = s.split_once("\r\n") {
        let n = usize::from_str_radix(len.trim(), 16).unwrap_or(0);
        if n == 0 || rest.len() < n {
            break;
        }
        out.push_str(&rest[..n]);
        s = rest[n..].trim_start_matches("\r\n");
    }
    out
}

/// A JSON request; returns (status, JSON body or Null).
pub async fn http_json(
    addr: SocketAddr,
    method: &str,
    path: &str,
    headers: &[(&str, &str)],
    body: Option<&Value>,
) -> (u16, Value) {
    let b = body.map(|v| v.to_string());
    let (code, text) = http(addr, method, path, headers, b.as_deref()).await;
    (code, serde_json::from_str(&text).unwrap_or(Value::Null))
}

/// A console server on 127.0.0.1 (free port) over `state`; commands go to the
/// returned receiver (a ROS node in the end-to-end test, the test itself in
/// the API test).
pub async fn start_server(
    state: Arc<Mutex<ConsoleState>>,
    access: Access,
    commands: CommandQueues,
    clock: Arc<dyn Fn() -> f64 + Send + Sync>,
    push_ms: u64,
) -> (SocketAddr, Server) {
    let listener = tokio::net::TcpListener::bind("127.0.0.1:0").await.unwrap();
    let addr = listener.local_addr().unwrap();
    let server = Server::new(
        state,
        access,
        commands,
        clock,
        PageConfig {
            tile_url: None,
            push_ms,
            version: "test",
        },
    );
    let s = server.clone();
    tokio::spawn(async move { s.serve(listener, std::future::pending()).await });
    (addr, server)
}

/// A fresh console state around the demo area.
pub fn new_state() -> Arc<Mutex<ConsoleState>> {
    Arc::new(Mutex::new(ConsoleState::new(Projection::at(
        41.18518, -8.7062,
    ))))
}

/// Whether chromium and chromedriver are installed; under CI=true their
/// absence fails the test instead of skipping it.
pub fn browser_available() -> bool {
    let ok = ["chromium", "chromedriver"].iter().all(|b| {
        Command::new(b)
            .arg("--version")
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .status()
            .is_ok_and(|s| s.success())
    });
    if !ok {
        imc_ros2_dev::ci::skip_or_fail(
            "chromium or chromedriver not installed (apt-get install chromium chromium-driver)",
        );
    }
    ok
}

const ELEMENT: &str = "element-6066-11e4-a52e-4f735466cecf";

/// A WebDriver session (chromedriver on a free loopback port, headless chromium).
pub struct Browser {
    addr: SocketAddr,
    session: String,
    driver: Child,
    _profile: tempfile::TempDir,
}

fn free_port() -> u16 {
    std::net::TcpListener::bind("127.0.0.1:0")
        .unwrap()
        .local_addr()
        .unwrap()
        .port()
}

impl Browser {
    /// Starts chromedriver and a headless chromium window of `w` x `h`.
    pub async fn start(w: u32, h: u32) -> Browser {
        let port = free_port();
        let driver = Command::new("chromedriver")
            .arg(format!("--port={port}"))
            .arg("--allowed-ips=127.0.0.1")
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .unwrap();
        let addr: SocketAddr = format!("127.0.0.1:{port}").parse().unwrap();
        let t0 = Instant::now();
        loop {
            if tokio::net::TcpStream::connect(addr).await.is_ok() {
                break;
            }
            assert!(
                t0.elapsed() < Duration::from_secs(30),
                "chromedriver did not start"
            );
            tokio::time::sleep(Duration::from_millis(100)).await;
        }
        let profile = tempfile::tempdir().unwrap();
        let caps = json!({"capabilities": {"alwaysMatch": {
            "browserName": "chrome",
            "goog:loggingPrefs": {"browser": "ALL"},
            "goog:chromeOptions": {
                "binary": "/usr/bin/chromium",
                "args": ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic",
                         "--no-first-run", "--disable-background-networking",
                         "--disable-component-update", "--disable-sync",
                         "--disable-dev-shm-usage",
                         format!("--window-size={w},{h}"),
                         format!("--user-data-dir={}", profile.path().display())]
            }
        }}});
        let (code, v) = http_json(addr, "POST", "/session", &[], Some(&caps)).await;
        assert_eq!(code, 200, "new session: {v}");
        let session = v["value"]["sessionId"].as_str().unwrap().to_owned();
        Browser {
            addr,
            session,
            driver,
            _profile: profile,
        }
    }

    /// A WebDriver command; panics on a WebDriver error.
    pub async fn cmd(&self, method: &str, path: &str, body: Value) -> Value {
        let p = format!("/session/{}{path}", self.session);
        let b = if method == "GET" { None } else { Some(&body) };
        let (code, v) = http_json(self.addr, method, &p, &[], b).await;
        assert_eq!(code, 200, "WebDriver {method} {path}: {v}");
        v["value"].clone()
    }

    /// Opens `url`.
    pub async fn goto(&self, url: &str) {
        self.cmd("POST", "/url", json!({ "url": url })).await;
    }

    /// Runs `script` (a function body; `arguments` are `args`), returns its value.
    pub async fn js(&self, script: &str, args: Value) -> Value {
        self.cmd(
            "POST",
            "/execute/sync",
            json!({"script": script, "args": args}),
        )
        .await
    }

    /// The element id of the first match of `css`.
    pub async fn find(&self, css: &str) -> String {
        let v = self
            .cmd(
                "POST",
                "/element",
                json!({"using": "css selector", "value": css}),
            )
            .await;
        v[ELEMENT].as_str().unwrap().to_owned()
    }

    /// Clicks the element matching `css`.
    pub async fn click(&self, css: &str) {
        let id = self.find(css).await;
        self.cmd("POST", &format!("/element/{id}/click"), json!({}))
            .await;
    }

    /// Replaces the text of the input matching `css` with `text`.
    pub async fn type_into(&self, css: &str, text: &str) {
        let id = self.find(css).await;
        self.cmd("POST", &format!("/element/{id}/clear"), json!({}))
            .await;
        self.cmd(
            "POST",
            &format!("/element/{id}/value"),
            json!({ "text": text }),
        )
        .await;
    }

    /// A real mouse click at (`dx`, `dy`) px from the centre of the element `css`.
    pub async fn click_at(&self, css: &str, dx: i64, dy: i64) {
        let id = self.find(css).await;
        let mut origin = serde_json::Map::new();
        origin.insert(ELEMENT.into(), Value::String(id));
        self.cmd(
            "POST",
            "/actions",
            json!({"actions": [{"type": "pointer", "id": "mouse",
            "parameters": {"pointerType": "mouse"},
            "actions": [
                {"type": "pointerMove", "origin": Value::Object(origin), "x": dx, "y": dy},
                {"type": "pointerDown", "button": 0},
                {"type": "pause", "duration": 50},
                {"type": "pointerUp", "button": 0}
            ]}]}),
        )
        .await;
    }

    /// Writes a PNG screenshot of the window to `path`.
    pub async fn screenshot(&self, path: &Path) {
        use base64::Engine as _;
        let v = self.cmd("GET", "/screenshot", Value::Null).await;
        let png = base64::engine::general_purpose::STANDARD
            .decode(v.as_str().unwrap())
            .unwrap();
        std::fs::create_dir_all(path.parent().unwrap()).unwrap();
        std::fs::write(path, png).unwrap();
    }

    /// The browser's console log since the last call (chromedriver's log).
    pub async fn log(&self) -> Vec<Value> {
        let p = format!("/session/{}/se/log", self.session);
        let (_, v) = http_json(
            self.addr,
            "POST",
            &p,
            &[],
            Some(&json!({"type": "browser"})),
        )
        .await;
        v["value"].as_array().cloned().unwrap_or_default()
    }

    /// Polls `script` until it returns true (JSON), or panics after `timeout`
    /// with `what` and the script's last value.
    pub async fn wait_js(&self, what: &str, timeout: Duration, script: &str) -> Value {
        let t0 = Instant::now();
        loop {
            let v = self.js(script, json!([])).await;
            if v.as_bool() == Some(true) || (v.is_object() && v["ok"] == json!(true)) {
                return v;
            }
            assert!(t0.elapsed() < timeout, "timed out waiting for {what}: {v}");
            tokio::time::sleep(Duration::from_millis(250)).await;
        }
    }

    /// Ends the session and chromedriver.
    pub async fn quit(mut self) {
        let p = format!("/session/{}", self.session);
        let _ = http(self.addr, "DELETE", &p, &[], None).await;
        let _ = self.driver.kill();
        let _ = self.driver.wait();
    }
}

impl Drop for Browser {
    fn drop(&mut self) {
        // A failed test still leaves no chromedriver behind.
        let _ = self.driver.kill();
        let _ = self.driver.wait();
    }
}
