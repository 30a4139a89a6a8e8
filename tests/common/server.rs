//! A `qsrmicro serve` (or `qsrmicro ui`) process for the tests that play over loopback
//! (`#[path = "common/server.rs"] mod server;`): started on a free port, its address read
//! from its log, killed if the test fails before it finishes.

// Each test file uses its own part of the helper.
#![allow(dead_code)]

use serde_json::Value;
use std::io::{BufRead, BufReader, Read};
use std::process::{Child, Command, Stdio};
use std::sync::mpsc;
use std::sync::{Arc, Mutex};
use std::time::Duration;

const BIN: &str = env!("CARGO_BIN_EXE_qsrmicro");

/// A running `qsrmicro serve`; killed if the test fails before it finishes.
pub struct Server {
    child: Option<Child>,
    pub addr: String,
    stderr: Arc<Mutex<String>>,
}

impl Server {
    /// Starts `qsrmicro serve --port 0 ARGS` and waits for the address it listens on.
    pub fn start(args: &[&str]) -> Server {
        Server::start_command("serve", args)
    }

    /// Starts `qsrmicro COMMAND --port 0 ARGS` (`serve` or `ui`) and waits for the
    /// address it listens on.
    pub fn start_command(command: &str, args: &[&str]) -> Server {
        let mut child = Command::new(BIN)
            .arg(command)
            .args(["--port", "0"])
            .args(args)
            .env("RUST_LOG", "qsrmicro=info")
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .expect("spawn qsrmicro serve");
        let stderr = Arc::new(Mutex::new(String::new()));
        let (tx, rx) = mpsc::channel();
        let pipe = child.stderr.take().unwrap();
        let log = Arc::clone(&stderr);
        std::thread::spawn(move || {
            for line in BufReader::new(pipe).lines() {
                let Ok(line) = line else { break };
                if let Some(addr) = line.split("listening on ").nth(1) {
                    let addr = addr.split(';').next().unwrap_or_default();
                    let _ = tx.send(addr.trim().to_string());
                }
                let mut l = log.lock().unwrap();
                l.push_str(&line);
                l.push('\n');
            }
        });
        let addr = rx
            .recv_timeout(Duration::from_secs(60))
            .unwrap_or_else(|_| {
                let _ = child.kill();
                panic!("{command} printed no address: {}", stderr.lock().unwrap())
            });
        assert!(addr.starts_with("127.0.0.1:"), "{addr}");
        Server {
            child: Some(child),
            addr,
            stderr,
        }
    }

    pub fn stderr(&self) -> String {
        self.stderr.lock().unwrap().clone()
    }

    /// Sends the server Ctrl-C (SIGINT) and waits for it to exit.
    pub fn interrupt(mut self) {
        let mut child = self.child.take().unwrap();
        let ok = Command::new("kill")
            .args(["-INT", &child.id().to_string()])
            .status()
            .is_ok_and(|s| s.success());
        assert!(ok, "kill -INT failed");
        let _ = child.wait();
    }

    /// Waits for the server to exit by itself with a failure; returns its stderr.
    pub fn fail(mut self) -> String {
        let mut child = self.child.take().unwrap();
        let status = child.wait().unwrap();
        std::thread::sleep(Duration::from_millis(50));
        assert!(
            !status.success(),
            "the server did not fail: {}",
            self.stderr()
        );
        self.stderr()
    }

    /// Waits for the server to exit by itself and returns its `--json` object.
    pub fn finish(mut self) -> Value {
        let mut child = self.child.take().unwrap();
        let mut out = String::new();
        child
            .stdout
            .take()
            .unwrap()
            .read_to_string(&mut out)
            .unwrap();
        let status = child.wait().unwrap();
        // Let the stderr thread catch up with the last lines.
        std::thread::sleep(Duration::from_millis(50));
        assert!(status.success(), "serve failed: {}", self.stderr());
        serde_json::from_str(out.trim())
            .unwrap_or_else(|e| panic!("serve --json printed {out:?}: {e}; {}", self.stderr()))
    }
}

impl Drop for Server {
    fn drop(&mut self) {
        if let Some(mut c) = self.child.take() {
            let _ = c.kill();
            let _ = c.wait();
        }
    }
}
