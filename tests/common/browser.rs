//! Debian's chromium, headless, driven through chromedriver (W3C WebDriver) for the
//! browser tests (`#[path = "common/browser.rs"] mod browser;`). Missing chromium is a
//! skip locally and a failure where `QSRMICRO_REQUIRE_BROWSER=1` (`.ci/run` sets it).

#![allow(dead_code)]

use fantoccini::{Client, ClientBuilder};
use std::net::TcpListener;
use std::os::unix::process::CommandExt;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

/// Set to `1` to make a missing chromium a test failure instead of a skip.
pub const REQUIRE_BROWSER: &str = "QSRMICRO_REQUIRE_BROWSER";

const CHROMIUM: &str = "/usr/bin/chromium";

/// A running chromedriver with one headless chromium session; both end on drop.
pub struct Browser {
    pub client: Client,
    driver: Child,
}

fn chromedriver() -> Option<PathBuf> {
    ["/usr/bin/chromedriver", "/usr/lib/chromium/chromedriver"]
        .iter()
        .map(PathBuf::from)
        .find(|p| p.exists())
}

/// Whether the browser is installed; if not, prints a skip (or panics when required).
pub fn available() -> bool {
    let have = Path::new(CHROMIUM).exists() && chromedriver().is_some();
    if !have {
        let required = std::env::var(REQUIRE_BROWSER).is_ok_and(|v| v == "1");
        assert!(
            !required,
            "{CHROMIUM} or chromedriver is missing ({REQUIRE_BROWSER}=1 makes this a failure; apt-get install chromium chromium-driver)"
        );
        let msg = format!(
            "SKIPPED: {CHROMIUM} or chromedriver not found (apt-get install chromium chromium-driver; set {REQUIRE_BROWSER}=1 to fail instead)"
        );
        println!("{msg}");
        eprintln!("{msg}");
    }
    have
}

fn free_port() -> u16 {
    TcpListener::bind("127.0.0.1:0")
        .and_then(|l| l.local_addr())
        .map(|a| a.port())
        .expect("a free port")
}

impl Browser {
    /// Starts chromedriver and a headless chromium of `width` × `height` CSS px with a
    /// fresh profile in `profile`.
    pub async fn start(profile: &Path, width: u32, height: u32) -> Browser {
        let _ = std::fs::remove_dir_all(profile);
        std::fs::create_dir_all(profile).unwrap();
        let port = free_port();
        // Its own process group: chromium's processes join it, and a test that fails
        // before `close` still ends them all (see `Drop`).
        let driver = Command::new(chromedriver().unwrap())
            .arg(format!("--port={port}"))
            .process_group(0)
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .expect("spawn chromedriver");
        let args = [
            "--headless".to_string(),
            "--no-sandbox".into(),
            "--disable-gpu".into(),
            "--disable-quic".into(),
            "--no-first-run".into(),
            "--disable-background-networking".into(),
            "--disable-component-update".into(),
            "--disable-sync".into(),
            "--disable-dev-shm-usage".into(),
            format!("--window-size={width},{height}"),
            format!("--user-data-dir={}", profile.display()),
        ];
        let mut caps = serde_json::Map::new();
        caps.insert(
            "goog:chromeOptions".into(),
            serde_json::json!({ "binary": CHROMIUM, "args": args }),
        );
        let url = format!("http://127.0.0.1:{port}");
        let until = Instant::now() + Duration::from_secs(30);
        let client = loop {
            let connector = hyper_util::client::legacy::connect::HttpConnector::new();
            match ClientBuilder::new(connector)
                .capabilities(caps.clone())
                .connect(&url)
                .await
            {
                Ok(c) => break c,
                Err(e) if Instant::now() > until => panic!("chromedriver at {url}: {e}"),
                Err(_) => tokio::time::sleep(Duration::from_millis(200)).await,
            }
        };
        Browser { client, driver }
    }

    /// Runs `script` (a function body; `return` gives the value) in the page.
    pub async fn js(&self, script: &str) -> serde_json::Value {
        self.client
            .execute(script, vec![])
            .await
            .unwrap_or_else(|e| panic!("script failed: {e}\n{script}"))
    }

    /// Polls `script` until it returns something truthy (or panics after `secs`).
    pub async fn wait_for(&self, script: &str, secs: u64, what: &str) -> serde_json::Value {
        let until = Instant::now() + Duration::from_secs(secs);
        loop {
            let v = self.js(script).await;
            let truthy = !matches!(v, serde_json::Value::Null | serde_json::Value::Bool(false))
                && v != serde_json::json!(0);
            if truthy {
                return v;
            }
            assert!(Instant::now() < until, "timed out waiting for {what}");
            tokio::time::sleep(Duration::from_millis(30)).await;
        }
    }

    /// Ends the session (chromium quits) and the driver.
    pub async fn close(self) {
        let _ = self.client.clone().close().await;
    }
}

impl Drop for Browser {
    /// Ends chromedriver and every chromium process it started (its process group).
    fn drop(&mut self) {
        let group = format!("-{}", self.driver.id());
        let _ = Command::new("kill").args(["-KILL", "--", &group]).status();
        let _ = self.driver.wait();
    }
}
