//! The self-contained HTML report: what the page holds, and (with a Chromium on
//! `PATH`) that it loads from `file://` without errors or fetches and that its
//! replay plays.

mod common;
mod team;

use base64::Engine as _;
use formation::io::output::Columns;
use formation_report::compare::table;
use formation_report::data::RunData;
use formation_report::report::{comparison_report, escape, format_value, run_report};
use serde_json::{Value, json};
use std::io::{BufRead, BufReader, Read, Write};
use std::net::TcpStream;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::sync::mpsc;
use std::time::{Duration, Instant};

const DUMMY_SVG: &str = "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"10\" height=\"10\"><rect width=\"10\" height=\"10\"/></svg>";

/// Namespace URIs: names, not addresses; nothing is fetched from them.
const NAMESPACES: [&str; 4] = [
    "http://www.w3.org/2000/svg",
    "http://www.w3.org/1999/xlink",
    "http://www.w3.org/1999/xhtml",
    "http://www.w3.org/XML/1998/namespace",
];

/// Every way `html` could point outside itself, described.
fn external_references(html: &str) -> Vec<String> {
    let lower = html.to_ascii_lowercase();
    let context = |at: usize| {
        let start = lower[..at]
            .char_indices()
            .rev()
            .nth(30)
            .map_or(0, |(i, _)| i);
        let end = lower[at..]
            .char_indices()
            .nth(60)
            .map_or(lower.len(), |(i, _)| at + i);
        html[start..end].to_owned()
    };
    let mut found = Vec::new();
    // Spans of allowed namespace URIs, as attribute values of xmlns or xmlns:prefix.
    let mut allowed: Vec<(usize, usize)> = Vec::new();
    for scheme in ["http:", "https:"] {
        for (at, _) in lower.match_indices(scheme) {
            // The attribute this value belongs to: `name="` just before it.
            let in_xmlns = lower[..at].strip_suffix("=\"").is_some_and(|b| {
                b.rsplit(|c: char| c.is_whitespace())
                    .next()
                    .is_some_and(|attr| attr == "xmlns" || attr.starts_with("xmlns:"))
            });
            let uri_end = lower[at..].find('"').map_or(lower.len(), |i| at + i);
            let uri = &html[at..uri_end];
            if in_xmlns && NAMESPACES.contains(&uri) {
                allowed.push((at, uri_end));
            } else {
                found.push(format!("a URL: …{}…", context(at)));
            }
        }
    }
    let inside_allowed = |at: usize| allowed.iter().any(|&(a, b)| at >= a && at < b);
    for (at, _) in lower.match_indices("//") {
        if inside_allowed(at) {
            continue;
        }
        let host: String = lower[at + 2..]
            .chars()
            .take_while(|c| c.is_ascii_alphanumeric() || *c == '.' || *c == '-')
            .collect();
        if host.contains('.') && host.starts_with(|c: char| c.is_ascii_alphanumeric()) {
            found.push(format!("a protocol-relative address: …{}…", context(at)));
        }
    }
    for attr in ["src=", "href=", "action=", "poster=", "srcset="] {
        for (at, _) in lower.match_indices(attr) {
            let value = lower[at + attr.len()..].trim_start_matches(['"', '\'']);
            if !(value.starts_with('#') || value.starts_with("data:")) {
                found.push(format!("an attribute {attr}: …{}…", context(at)));
            }
        }
    }
    for (at, _) in lower.match_indices("url(") {
        let value = lower[at + 4..].trim_start_matches(['"', '\'', ' ']);
        if !(value.starts_with('#') || value.starts_with("data:")) {
            found.push(format!("a CSS url(): …{}…", context(at)));
        }
    }
    for word in [
        "@import",
        "fetch(",
        "xmlhttprequest",
        "websocket",
        "eventsource",
        "import(",
    ] {
        for (at, _) in lower.match_indices(word) {
            found.push(format!("{word}: …{}…", context(at)));
        }
    }
    found
}

/// The JSON in `<script type="application/json" id="run-data">`.
fn run_data_json(html: &str) -> Value {
    let open = "<script type=\"application/json\" id=\"run-data\">";
    let start = html.find(open).expect("the run-data element") + open.len();
    let end = start + html[start..].find("</script>").expect("its end");
    serde_json::from_str(&html[start..end]).expect("run-data is JSON")
}

#[test]
fn the_page_holds_the_run_and_points_nowhere() {
    let dir = common::scratch("report-contents");
    let folder = common::run_folder(&dir, "paper-formation", 20.0);
    let run = RunData::load(&folder).unwrap();
    let svg = format!("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n{DUMMY_SVG}");
    let html = run_report(&run, &[("A dummy figure", &svg)]);

    assert!(html.starts_with("<!DOCTYPE html>"));
    assert!(html.contains("<h1 id=\"run-name\">paper-formation</h1>"));
    let description = run.scenario.description.as_deref().unwrap();
    assert!(html.contains(&escape(description)));
    let formation = run.summary.formation.as_ref().unwrap();
    for value in [
        formation.final_e,
        formation.max_e,
        formation.final_position_rms,
        run.summary.leader.max_position_error,
        run.summary
            .estimation
            .as_ref()
            .unwrap()
            .final_max_speed_error,
    ] {
        let cell = format!("title=\"{value:?}\">{}</td>", format_value(value));
        assert!(html.contains(&cell), "{cell} is not in the page");
    }
    for id in [
        "metrics-leader",
        "metrics-formation",
        "metrics-estimation",
        "metrics-followers",
    ] {
        assert!(html.contains(&format!("id=\"{id}\"")), "no table {id}");
    }
    // The scenario, escaped, in a <pre>.
    assert!(html.contains(&format!(
        "<pre class=\"toml\" id=\"scenario-toml\">{}</pre>",
        escape(&run.scenario_toml)
    )));
    assert!(run.scenario_toml.contains("\"pi/4\"") && html.contains("&quot;pi/4&quot;"));
    // The figure under its title, inline, without its XML declaration.
    assert!(html.contains("<h3>A dummy figure</h3>\n<div class=\"svg\"><svg xmlns="));
    assert!(!html.contains("<?xml"));
    // The replay's controls.
    for id in [
        "replay-canvas",
        "play",
        "speed",
        "time-slider",
        "time-display",
        "legend",
    ] {
        assert!(html.contains(&format!("id=\"{id}\"")), "no element {id}");
    }
    for speed in ["0.25×", "16×"] {
        assert!(html.contains(speed));
    }
    // The data, compact and complete.
    let data = run_data_json(&html);
    let replay = &data["runs"][0];
    assert_eq!(replay["name"], "paper-formation");
    assert_eq!(replay["t"].as_array().unwrap().len(), run.frames.len());
    assert_eq!(
        replay["leader"].as_array().unwrap().len(),
        3 * run.frames.len()
    );
    assert_eq!(replay["followerPoses"].as_array().unwrap().len(), 3);
    assert_eq!(
        replay["formationPoints"][2].as_array().unwrap().len(),
        2 * run.frames.len()
    );
    assert_eq!(replay["links"], json!([[0, 1], [1, 2]]));
    assert_eq!(replay["hearsLeader"], json!([0]));
    let last = run.frames.last().unwrap();
    let x = replay["leader"][3 * (run.frames.len() - 1)]
        .as_f64()
        .unwrap();
    assert!((x - last.leader.x).abs() <= 5e-5);
    for v in replay["followerPoses"][0].as_array().unwrap() {
        let text = v.to_string();
        let decimals = text.split('.').nth(1).map_or(0, str::len);
        assert!(decimals <= 4, "{text} is not rounded");
    }
    // Nothing external.
    let external = external_references(&html);
    assert!(external.is_empty(), "{external:#?}");
    // The check itself sees what it must.
    for bad in [
        "<img src=\"https://example.com/a.png\">",
        "<script src=\"//cdn.example.com/x.js\"></script>",
        "<link rel=\"stylesheet\" href=\"style.css\">",
        "<style>@font-face { src: url(font.woff) }</style>",
        "<svg xmlns=\"http://example.com/ns\"></svg>",
    ] {
        assert!(!external_references(bad).is_empty(), "{bad} passed");
    }
    assert!(external_references(DUMMY_SVG).is_empty());
    // A name that tries to close the data's script stays inside it.
    let mut odd = run.clone();
    odd.name = "</script><script>alert(1)</script>".to_owned();
    let html = run_report(&odd, &[]);
    assert_eq!(run_data_json(&html)["runs"][0]["name"], odd.name.as_str());
    assert!(!html.contains("<script>alert(1)"));
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_comparison_renders_its_table_and_a_replay_per_run() {
    let dir = common::scratch("report-comparison");
    let a = RunData::load(&common::run_folder(&dir, "paper-formation", 5.0)).unwrap();
    let b = RunData::load(&common::run_folder(&dir, "paper-leader-tracking", 5.0)).unwrap();
    let runs = [a, b];
    let table = table(&runs);
    let final_e = table.rows.iter().find(|r| r.metric == "final E").unwrap();
    let html = formation_report::report::comparison_report(&runs, &table, &[("E(t)", DUMMY_SVG)]);
    assert!(html.contains("<th scope=\"row\">final E</th>"));
    let cell = format!(
        "<td class=\"num\" title=\"{}\">{}</td>",
        final_e.exact[0], final_e.shown[0]
    );
    assert!(html.contains(&cell), "no {cell}");
    // The leader-only run has no E.
    assert!(html.contains("<td class=\"num\" title=\"\">–</td>"));
    assert!(html.contains("id=\"run-select\""));
    assert!(html.contains("<h3>E(t)</h3>"));
    let data = run_data_json(&html);
    assert_eq!(data["runs"].as_array().unwrap().len(), 2);
    assert_eq!(data["runs"][1]["followers"], 0);
    let external = external_references(&html);
    assert!(external.is_empty(), "{external:#?}");
    std::fs::remove_dir_all(&dir).unwrap();
}

// ---------------------------------------------------------------------------
// The browser test.

/// How long the whole browser session may take.
const BUDGET: Duration = Duration::from_secs(60);

fn find_chromium() -> Option<PathBuf> {
    let path = std::env::var_os("PATH")?;
    ["chromium", "chromium-browser", "google-chrome"]
        .iter()
        .flat_map(|name| std::env::split_paths(&path).map(move |dir| dir.join(name)))
        .find(|candidate| candidate.is_file())
}

/// A headless Chromium, killed (with its whole process group) when dropped.
struct Browser {
    child: Child,
    profile: PathBuf,
    stderr: mpsc::Receiver<String>,
    log: Vec<String>,
}

impl Browser {
    fn launch(program: &Path, scratch: &Path) -> Browser {
        use std::os::unix::process::CommandExt as _;
        let profile = scratch.join("chromium-profile");
        std::fs::create_dir_all(&profile).unwrap();
        let mut child = Command::new(program)
            .args([
                "--headless",
                "--no-sandbox",
                "--disable-gpu",
                "--disable-quic",
                "--no-first-run",
                "--disable-background-networking",
                "--disable-component-update",
                "--disable-sync",
                "--hide-scrollbars",
                "--window-size=1280,1000",
            ])
            .arg(format!("--user-data-dir={}", profile.display()))
            .args(["--remote-debugging-port=0", "about:blank"])
            .stdin(Stdio::null())
            .stdout(Stdio::null())
            .stderr(Stdio::piped())
            .process_group(0)
            .spawn()
            .expect("chromium starts");
        let stderr = child.stderr.take().unwrap();
        let (send, receive) = mpsc::channel();
        // Drain stderr for the whole life of the browser, so that it never blocks on it.
        std::thread::spawn(move || {
            for line in BufReader::new(stderr).lines() {
                let Ok(line) = line else { break };
                if send.send(line).is_err() {
                    break;
                }
            }
        });
        Browser {
            child,
            profile,
            stderr: receive,
            log: Vec::new(),
        }
    }

    /// The browser's DevTools address, `(port, ws url)`, from its stderr.
    fn devtools(&mut self, deadline: Instant) -> (u16, String) {
        const PREFIX: &str = "DevTools listening on ";
        loop {
            let left = deadline.saturating_duration_since(Instant::now());
            match self.stderr.recv_timeout(left) {
                Ok(line) => {
                    if let Some(at) = line.find(PREFIX) {
                        let url = line[at + PREFIX.len()..].trim().to_owned();
                        let port = url
                            .strip_prefix("ws://127.0.0.1:")
                            .and_then(|rest| rest.split('/').next())
                            .and_then(|p| p.parse().ok())
                            .unwrap_or_else(|| panic!("unexpected DevTools address {url}"));
                        return (port, url);
                    }
                    self.log.push(line);
                }
                Err(_) => panic!(
                    "chromium printed no DevTools address in time; its stderr:\n{}",
                    self.log.join("\n")
                ),
            }
        }
    }
}

impl Drop for Browser {
    fn drop(&mut self) {
        let group = format!("-{}", self.child.id());
        let exited = |child: &mut Child, within: Duration| {
            let until = Instant::now() + within;
            while Instant::now() < until {
                if matches!(child.try_wait(), Ok(Some(_))) {
                    return true;
                }
                std::thread::sleep(Duration::from_millis(50));
            }
            false
        };
        if !exited(&mut self.child, Duration::from_secs(3)) {
            let _ = Command::new("kill").args(["-TERM", "--", &group]).status();
            if !exited(&mut self.child, Duration::from_secs(3)) {
                let _ = self.child.kill();
                let _ = self.child.wait();
            }
        }
        // Any helper process left in the browser's own group.
        let _ = Command::new("kill")
            .args(["-KILL", "--", &group])
            .stderr(Stdio::null())
            .status();
        let _ = std::fs::remove_dir_all(&self.profile);
    }
}

/// `GET path` on the DevTools HTTP endpoint, as JSON.
///
/// HTTP/1.1 with `Connection: close`: recent Chromiums close an HTTP/1.0
/// request without an answer. The body is read by its `Content-Length`.
fn http_json(port: u16, path: &str, deadline: Instant) -> Value {
    let address = std::net::SocketAddr::from(([127, 0, 0, 1], port));
    let left = deadline
        .saturating_duration_since(Instant::now())
        .max(Duration::from_millis(1));
    let mut stream = TcpStream::connect_timeout(&address, left).expect("connect to DevTools");
    stream.set_read_timeout(Some(left)).unwrap();
    stream.set_write_timeout(Some(left)).unwrap();
    write!(
        stream,
        "GET {path} HTTP/1.1\r\nHost: 127.0.0.1:{port}\r\nConnection: close\r\n\r\n"
    )
    .unwrap();
    let mut response = Vec::new();
    let mut chunk = [0u8; 8192];
    let body_start = loop {
        if let Some(at) = response.windows(4).position(|w| w == b"\r\n\r\n") {
            break at + 4;
        }
        let read = stream.read(&mut chunk).expect("read the DevTools answer");
        assert!(read > 0, "DevTools closed the connection: {response:?}");
        response.extend_from_slice(&chunk[..read]);
    };
    let head = String::from_utf8_lossy(&response[..body_start]).into_owned();
    assert!(
        head.starts_with("HTTP/1.") && head.contains(" 200"),
        "{head}"
    );
    let length = head
        .lines()
        .find_map(|l| {
            let (name, value) = l.split_once(':')?;
            name.eq_ignore_ascii_case("content-length")
                .then(|| value.trim().parse::<usize>().ok())?
        })
        .unwrap_or(usize::MAX);
    while response.len() - body_start < length {
        let read = stream.read(&mut chunk).expect("read the DevTools answer");
        if read == 0 {
            break;
        }
        response.extend_from_slice(&chunk[..read]);
    }
    let body = String::from_utf8_lossy(&response[body_start..]);
    serde_json::from_str(&body).unwrap_or_else(|e| panic!("{e}: {body}"))
}

/// A Chrome DevTools Protocol session over one target's WebSocket.
struct Cdp {
    socket: tungstenite::WebSocket<TcpStream>,
    next_id: u64,
    events: Vec<Value>,
    deadline: Instant,
}

impl Cdp {
    fn connect(url: &str, deadline: Instant) -> Cdp {
        let rest = url.strip_prefix("ws://").expect("a ws:// url");
        let host = rest.split('/').next().unwrap();
        let stream = TcpStream::connect(host).expect("connect to the page");
        stream
            .set_read_timeout(Some(deadline.saturating_duration_since(Instant::now())))
            .unwrap();
        let (socket, _) = tungstenite::client::client(url, stream)
            .unwrap_or_else(|e| panic!("WebSocket handshake with {url}: {e}"));
        socket
            .get_ref()
            .set_read_timeout(Some(Duration::from_millis(100)))
            .unwrap();
        Cdp {
            socket,
            next_id: 0,
            events: Vec::new(),
            deadline,
        }
    }

    /// One message, or `None` when none came within the read timeout.
    fn receive(&mut self) -> Option<Value> {
        assert!(
            Instant::now() < self.deadline,
            "the browser session ran out of time; events so far: {:#?}",
            self.events
        );
        match self.socket.read() {
            Ok(tungstenite::Message::Text(text)) => {
                Some(serde_json::from_str(text.as_str()).expect("CDP speaks JSON"))
            }
            Ok(_) => None,
            Err(tungstenite::Error::Io(e))
                if matches!(
                    e.kind(),
                    std::io::ErrorKind::WouldBlock | std::io::ErrorKind::TimedOut
                ) =>
            {
                None
            }
            Err(e) => panic!("the DevTools connection failed: {e}"),
        }
    }

    /// Calls `method` and returns its result; events meanwhile are kept.
    fn call(&mut self, method: &str, params: Value) -> Value {
        self.next_id += 1;
        let id = self.next_id;
        let message = json!({"id": id, "method": method, "params": params}).to_string();
        self.socket
            .send(tungstenite::Message::text(message))
            .unwrap_or_else(|e| panic!("sending {method}: {e}"));
        loop {
            let Some(message) = self.receive() else {
                continue;
            };
            if message["id"].as_u64() == Some(id) {
                if let Some(error) = message.get("error") {
                    panic!("{method} failed: {error}");
                }
                return message["result"].clone();
            }
            if message.get("method").is_some() {
                self.events.push(message);
            }
        }
    }

    /// Waits for the event `method`, looking at those from index `since` on.
    fn wait_event(&mut self, method: &str, since: usize) -> Value {
        loop {
            if let Some(event) = self.events[since..].iter().find(|e| e["method"] == method) {
                return event.clone();
            }
            if let Some(message) = self.receive()
                && message.get("method").is_some()
            {
                self.events.push(message);
            }
        }
    }

    /// Collects events for `duration`.
    fn pump(&mut self, duration: Duration) {
        let until = Instant::now() + duration;
        while Instant::now() < until {
            if let Some(message) = self.receive()
                && message.get("method").is_some()
            {
                self.events.push(message);
            }
        }
    }

    /// The value of a JavaScript expression (JSON-serialisable).
    fn evaluate(&mut self, expression: &str) -> Value {
        let result = self.call(
            "Runtime.evaluate",
            json!({"expression": expression, "returnByValue": true}),
        );
        if let Some(details) = result.get("exceptionDetails") {
            panic!("{expression} threw: {details:#}");
        }
        result["result"]["value"].clone()
    }

    /// Events that show a problem: errors, failed loads, fetches of anything but
    /// the page itself.
    fn problems(&self, pages: &[&str]) -> Vec<String> {
        let mut problems = Vec::new();
        for event in &self.events {
            let params = &event["params"];
            let bad = match event["method"].as_str().unwrap_or("") {
                "Runtime.exceptionThrown" | "Network.loadingFailed" => true,
                "Runtime.consoleAPICalled" => {
                    matches!(params["type"].as_str(), Some("error" | "assert"))
                }
                "Log.entryAdded" => params["entry"]["level"] == "error",
                "Network.requestWillBeSent" => {
                    let url = params["request"]["url"].as_str().unwrap_or("");
                    !(pages.contains(&url) || url.starts_with("data:") || url.starts_with("about:"))
                }
                _ => false,
            };
            if bad {
                problems.push(format!("{event:#}"));
            }
        }
        problems
    }
}

impl Cdp {
    /// Opens `url` and waits for its load event; fails on any problem so far.
    fn navigate(&mut self, url: &str, pages: &[&str]) {
        let since = self.events.len();
        let navigated = self.call("Page.navigate", json!({"url": url}));
        assert!(navigated.get("errorText").is_none(), "{navigated:#}");
        self.wait_event("Page.loadEventFired", since);
        self.pump(Duration::from_millis(300));
        self.assert_no_problems(pages, url);
    }

    fn assert_no_problems(&self, pages: &[&str], when: &str) {
        let problems = self.problems(pages);
        assert!(
            problems.is_empty(),
            "problems ({when}):\n{}",
            problems.join("\n")
        );
    }

    /// A PNG of the viewport, or of the whole page, written to `path`.
    fn screenshot(&mut self, path: &Path, whole_page: bool) -> Vec<u8> {
        let mut params = json!({"format": "png"});
        if whole_page {
            let metrics = self.call("Page.getLayoutMetrics", json!({}));
            let size = &metrics["cssContentSize"];
            params["captureBeyondViewport"] = json!(true);
            params["clip"] = json!({"x": 0, "y": 0, "width": size["width"],
                "height": size["height"], "scale": 1});
        }
        let shot = self.call("Page.captureScreenshot", params);
        let png = base64::engine::general_purpose::STANDARD
            .decode(shot["data"].as_str().expect("screenshot data"))
            .unwrap();
        std::fs::write(path, &png).unwrap();
        println!("screenshot: {}", path.display());
        assert!(png.starts_with(b"\x89PNG\r\n\x1a\n"));
        png
    }
}

/// The replay's state, as the page reports it.
#[derive(Debug)]
struct Replay {
    time: f64,
    positions: Vec<[f64; 2]>,
    display: String,
    playing: bool,
}

fn replay_state(cdp: &mut Cdp) -> Replay {
    let text = cdp.evaluate(
        "JSON.stringify({time: formationReplay.time(), positions: formationReplay.robotPositions(), \
         display: document.getElementById('time-display').textContent, \
         playing: formationReplay.playing()})",
    );
    let v: Value = serde_json::from_str(text.as_str().expect("a string")).unwrap();
    Replay {
        time: v["time"].as_f64().unwrap(),
        positions: v["positions"]
            .as_array()
            .unwrap()
            .iter()
            .map(|p| [p[0].as_f64().unwrap(), p[1].as_f64().unwrap()])
            .collect(),
        display: v["display"].as_str().unwrap().to_owned(),
        playing: v["playing"].as_bool().unwrap(),
    }
}

#[test]
fn the_report_loads_from_disk_and_its_replay_plays() {
    let Some(chromium) = find_chromium() else {
        if std::env::var_os("CI").is_some() {
            panic!("no chromium on PATH: CI must run the browser test");
        }
        println!("skipped: no chromium on PATH (install Debian's chromium to run this test)");
        return;
    };
    let dir = common::scratch("report-browser");
    let folder = common::run_folder(&dir, "paper-formation", 20.0);
    let run = RunData::load(&folder).unwrap();
    let html = run_report(&run, &[("dummy", DUMMY_SVG)]);
    let report = dir.join("report.html");
    std::fs::write(&report, &html).unwrap();
    let page_url = format!("file://{}", report.display());
    println!("report: {}", report.display());
    let alone = RunData::load(&common::run_folder(&dir, "paper-leader-tracking", 20.0)).unwrap();
    let runs = [run.clone(), alone];
    let comparison = dir.join("comparison.html");
    std::fs::write(
        &comparison,
        comparison_report(&runs, &table(&runs), &[("dummy", DUMMY_SVG)]),
    )
    .unwrap();
    let comparison_url = format!("file://{}", comparison.display());
    let toml = team::scenario("team-60", 60, false);
    let columns = Columns::Aggregate {
        robots: vec![3, 17],
    };
    let team_run = RunData::load(&team::run(&dir, "team-60", &toml, &columns)).unwrap();
    let aggregate = dir.join("aggregate.html");
    std::fs::write(&aggregate, run_report(&team_run, &[("dummy", DUMMY_SVG)])).unwrap();
    let aggregate_url = format!("file://{}", aggregate.display());

    let deadline = Instant::now() + BUDGET;
    let mut browser = Browser::launch(&chromium, &dir);
    let (port, browser_url) = browser.devtools(deadline);
    println!("chromium {} at {browser_url}", chromium.display());
    let page = loop {
        let targets = http_json(port, "/json/list", deadline);
        let page = targets.as_array().and_then(|t| {
            t.iter()
                .find(|t| t["type"] == "page")
                .and_then(|t| t["webSocketDebuggerUrl"].as_str())
                .map(str::to_owned)
        });
        if let Some(page) = page {
            break page;
        }
        assert!(Instant::now() < deadline, "no page target: {targets:#}");
        std::thread::sleep(Duration::from_millis(100));
    };
    let mut cdp = Cdp::connect(&page, deadline);
    for domain in ["Runtime", "Log", "Network", "Page"] {
        cdp.call(&format!("{domain}.enable"), json!({}));
    }
    let pages = [
        page_url.as_str(),
        comparison_url.as_str(),
        aggregate_url.as_str(),
    ];
    cdp.navigate(&page_url, &pages);

    // Paused at t = 0, then playing.
    let before = replay_state(&mut cdp);
    println!("before: {before:?}");
    assert!(!before.playing);
    assert_eq!(before.time, 0.0);
    assert_eq!(before.display, "t = 0.00 s");
    assert_eq!(before.positions.len(), 1 + run.followers);
    cdp.evaluate("document.getElementById('play').click(), true");
    let clicked = Instant::now();
    while clicked.elapsed() < Duration::from_millis(1500) {
        cdp.evaluate("formationReplay.time()");
        cdp.pump(Duration::from_millis(100));
    }
    let after = replay_state(&mut cdp);
    println!("after 1.5 s: {after:?}");
    assert!(after.playing, "it stopped playing");
    assert_ne!(
        after.display, before.display,
        "the time display did not change"
    );
    assert!(after.time > before.time + 0.2, "time did not advance");
    let moved = before
        .positions
        .iter()
        .zip(&after.positions)
        .any(|(a, b)| (a[0] - b[0]).hypot(a[1] - b[1]) > 1e-3);
    assert!(moved, "no robot moved");

    // The canvas shows something: many non-white pixels, and the leader's red.
    let painted = cdp.evaluate(
        "(() => { const c = document.getElementById('replay-canvas'); \
         const d = c.getContext('2d').getImageData(0, 0, c.width, c.height).data; \
         let ink = 0, red = 0; \
         for (let k = 0; k < d.length; k += 4) { \
           if (d[k] < 235 || d[k + 1] < 235 || d[k + 2] < 235) ink++; \
           if (d[k] > 180 && d[k + 1] < 80 && d[k + 2] < 80) red++; } \
         return [ink, red, c.width * c.height]; })()",
    );
    println!("canvas pixels (ink, red, all): {painted}");
    let ink = painted[0].as_f64().unwrap();
    assert!(ink > 0.002 * painted[2].as_f64().unwrap(), "a blank canvas");
    assert!(painted[1].as_f64().unwrap() > 10.0, "no leader drawn");

    // The replay in view, and a frame drawn there.
    cdp.evaluate("document.getElementById('replay').scrollIntoView({block: 'start'}), true");
    cdp.pump(Duration::from_millis(300));
    let png = cdp.screenshot(&dir.join("report-screenshot.png"), false);
    assert!(png.len() > 10_000, "a {} byte screenshot", png.len());

    // Pause, then scrub: the time follows the slider.
    cdp.evaluate("document.getElementById('play').click(), true");
    cdp.evaluate(
        "(() => { const s = document.getElementById('time-slider'); s.value = '10'; \
         s.dispatchEvent(new Event('input', {bubbles: true})); return true; })()",
    );
    cdp.pump(Duration::from_millis(200));
    let scrubbed = replay_state(&mut cdp);
    println!("scrubbed: {scrubbed:?}");
    assert!(!scrubbed.playing);
    assert_eq!(scrubbed.time, 10.0);
    assert_eq!(scrubbed.display, "t = 10.00 s");
    let at_ten = run
        .frames
        .iter()
        .min_by(|a, b| (a.t - 10.0).abs().total_cmp(&(b.t - 10.0).abs()))
        .unwrap();
    assert!((scrubbed.positions[0][0] - at_ten.leader.x).abs() < 1e-3);

    // Following the leader (zoomed in on the team), paused at t = 10 s.
    cdp.evaluate("document.getElementById('follow').click(), true");
    cdp.pump(Duration::from_millis(200));
    assert_eq!(replay_state(&mut cdp).time, 10.0);
    cdp.screenshot(&dir.join("report-screenshot-t10-follow.png"), false);
    cdp.screenshot(&dir.join("report-page.png"), true);
    cdp.assert_no_problems(&pages, "playing the run report");

    // The comparison: a replay per run, chosen with the run selector.
    cdp.navigate(&comparison_url, &pages);
    let first = replay_state(&mut cdp);
    assert_eq!(first.positions.len(), 1 + run.followers);
    cdp.evaluate(
        "(() => { const s = document.getElementById('run-select'); s.value = '1'; \
         s.dispatchEvent(new Event('change', {bubbles: true})); return true; })()",
    );
    cdp.evaluate("document.getElementById('play').click(), true");
    cdp.pump(Duration::from_millis(600));
    let second = replay_state(&mut cdp);
    println!("comparison, second run: {second:?}");
    assert_eq!(second.positions.len(), 1, "the leader-only run");
    assert!(second.playing && second.time > 0.1);
    cdp.screenshot(&dir.join("comparison-page.png"), true);
    cdp.assert_no_problems(&pages, "the comparison");

    // An aggregate run of 60 followers: the leader and the two selected ones.
    cdp.navigate(&aggregate_url, &pages);
    let start = replay_state(&mut cdp);
    assert_eq!(start.positions.len(), 3, "the leader, followers 3 and 17");
    let legend = cdp.evaluate(
        "JSON.stringify(Array.from(document.querySelectorAll('#legend .item'), e => e.textContent))",
    );
    let legend: Vec<String> = serde_json::from_str(legend.as_str().unwrap()).unwrap();
    let followers: Vec<&str> = legend
        .iter()
        .map(String::as_str)
        .filter(|l| l.starts_with("follower"))
        .collect();
    assert_eq!(followers, ["follower 3", "follower 17"], "{legend:?}");
    assert!(!legend.iter().any(|l| l.contains("link")), "{legend:?}");
    cdp.evaluate("document.getElementById('play').click(), true");
    cdp.pump(Duration::from_millis(600));
    let playing = replay_state(&mut cdp);
    println!("aggregate run: {playing:?}");
    assert!(playing.playing && playing.time > 0.1);
    assert!((playing.positions[1][0] - start.positions[1][0]).abs() > 1e-4);
    cdp.screenshot(&dir.join("aggregate-page.png"), true);
    cdp.assert_no_problems(&pages, "the aggregate run");

    // Close politely; the guard kills whatever is left.
    let _ = cdp.socket.send(tungstenite::Message::text(
        json!({"id": 1_000_000, "method": "Browser.close", "params": {}}).to_string(),
    ));
    let _ = cdp.socket.flush();
    drop(cdp);
    drop(browser);
}
