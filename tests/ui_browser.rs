//! `qsrmicro ui` in a real browser (Debian's chromium, headless, via chromedriver): a
//! person's episode on the kiting map — box-select the Vulture, right-click a point and
//! see it move, A-click a Zergling — then "play again" for a second episode; the recorded
//! trace holds exactly those commands at those frames and `train` accepts it. A
//! screenshot mid-episode (target/tmp/ui_browser/play.png) shows the units and their
//! bars. Orders are given while the game is paused, so the frame they apply on is the
//! frame they answer whatever the machine's load (in play an order applies on the first
//! frame after it arrives). A second test plays Fall of the Empire at Fastest and reports
//! the page's own draw times.

#[path = "common/browser.rs"]
mod browser;
#[path = "common/server.rs"]
mod server;

use browser::Browser;
use fantoccini::actions::{
    InputSource, KeyAction, KeyActions, MOUSE_BUTTON_LEFT, MOUSE_BUTTON_RIGHT, MouseActions,
    PointerAction,
};
use qsrmicro::game::Command as GameCommand;
use serde_json::{Value, json};
use server::Server;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Duration;

const BIN: &str = env!("CARGO_BIN_EXE_qsrmicro");
const F10: char = '\u{e03a}';
const VIEW: (u32, u32) = (1280, 800);

fn out_dir(name: &str) -> PathBuf {
    let d = Path::new(env!("CARGO_TARGET_TMPDIR")).join(name);
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

async fn key(b: &Browser, k: char) {
    let a = KeyActions::new("keys".into())
        .then(KeyAction::Down { value: k })
        .then(KeyAction::Up { value: k });
    b.client.perform_actions(a).await.unwrap();
}

fn to(x: f64, y: f64) -> PointerAction {
    PointerAction::MoveTo {
        duration: None,
        x: x.round(),
        y: y.round(),
    }
}

/// `qsrmicro ui` recording into `dir` as `player`, with `extra` options.
fn recording_ui(dir: &Path, player: &str, extra: &[&str]) -> Server {
    let mut args = vec!["--record", dir.to_str().unwrap(), "--player", player];
    args.extend_from_slice(extra);
    Server::start_command("ui", &args)
}

/// A headless browser of the test's window size (profile in `profile`) on the page at
/// `addr`, once `ready` (a script) is true, within `secs` seconds.
async fn open_page(addr: &str, profile: &Path, ready: &str, secs: u64, what: &str) -> Browser {
    let b = Browser::start(profile, VIEW.0, VIEW.1).await;
    b.client.goto(&format!("http://{addr}/")).await.unwrap();
    b.wait_for(ready, secs, what).await;
    b
}

/// The page of a game being played at `addr` (profile in `dir/profile`), once its first
/// frames have come.
async fn open_playing_page(addr: &str, dir: &Path) -> Browser {
    open_page(
        addr,
        &dir.join("profile"),
        "return qsr.game.frame && qsr.game.frame.frame >= 3",
        20,
        "frames",
    )
    .await
}

async fn click(b: &Browser, x: f64, y: f64, button: u64) {
    let a = MouseActions::new("mouse".into())
        .then(to(x, y))
        .then(PointerAction::Down { button })
        .then(PointerAction::Up { button });
    b.client.perform_actions(a).await.unwrap();
}

async fn drag(b: &Browser, from: (f64, f64), till: (f64, f64)) {
    let a = MouseActions::new("mouse".into())
        .then(to(from.0, from.1))
        .then(PointerAction::Down {
            button: MOUSE_BUTTON_LEFT,
        })
        .then(PointerAction::MoveTo {
            duration: Some(Duration::from_millis(120)),
            x: till.0.round(),
            y: till.1.round(),
        })
        .then(PointerAction::Up {
            button: MOUSE_BUTTON_LEFT,
        });
    b.client.perform_actions(a).await.unwrap();
}

/// Pauses (F10) and waits until the page has the paused state and no newer frame.
async fn pause(b: &Browser, paused: bool) {
    key(b, F10).await;
    b.wait_for(
        &format!("return qsr.game.state && qsr.game.state.paused === {paused}"),
        10,
        "the pause to take",
    )
    .await;
    if paused {
        // A frame sent just before the pause took may still be on its way.
        tokio::time::sleep(Duration::from_millis(150)).await;
    }
}

async fn units(b: &Browser) -> Vec<Value> {
    let v = b.js("return qsr.unitsOnScreen()").await;
    v.as_array().unwrap().clone()
}

/// The Vulture among the drawn units (see [`units`]).
async fn vulture(b: &Browser) -> Value {
    let us = units(b).await;
    us.iter()
        .find(|u| u["type"] == "Terran_Vulture")
        .expect("a Vulture is drawn")
        .clone()
}

async fn frame(b: &Browser) -> u64 {
    b.js("return qsr.game.frame ? qsr.game.frame.frame : -1")
        .await
        .as_i64()
        .unwrap()
        .max(0) as u64
}

fn num(v: &Value, k: &str) -> f64 {
    v[k].as_f64().unwrap_or_else(|| panic!("no {k} in {v}"))
}

/// Pixels of `png` within 8 of colour `rgb`; and how many distinct colours it has.
fn count_colour(img: &(Vec<u8>, usize), rgb: [u8; 3]) -> usize {
    img.0
        .chunks(img.1)
        .filter(|p| (0..3).all(|i| p[i].abs_diff(rgb[i]) <= 8))
        .count()
}

fn decode_png(bytes: &[u8]) -> (Vec<u8>, usize) {
    let mut r = png::Decoder::new(std::io::Cursor::new(bytes))
        .read_info()
        .unwrap();
    let mut buf = vec![0; r.output_buffer_size().unwrap()];
    let info = r.next_frame(&mut buf).unwrap();
    buf.truncate(info.buffer_size());
    let px = info.color_type.samples();
    (buf, px)
}

fn hex(c: &str) -> [u8; 3] {
    let h = c.trim_start_matches('#');
    let p = |i: usize| u8::from_str_radix(&h[i..i + 2], 16).unwrap();
    [p(0), p(2), p(4)]
}

#[tokio::test(flavor = "current_thread")]
async fn a_person_plays_kiting_in_chromium_and_the_trace_trains() {
    if !browser::available() {
        return;
    }
    let dir = out_dir("ui_browser");
    let rec = dir.join("traces");
    let srv = recording_ui(&rec, "tester", &["--seed", "7", "--frame-limit", "900"]);
    let b = open_playing_page(&srv.addr, &dir).await;

    // Box-select the Vulture (paused: the orders below answer a known frame).
    pause(&b, true).await;
    let vulture = vulture(&b).await;
    let (cx, cy) = (num(&vulture, "cx"), num(&vulture, "cy"));
    drag(&b, (cx - 45.0, cy - 45.0), (cx + 45.0, cy + 45.0)).await;
    let selected = b.js("return [...qsr.ui.selected]").await;
    assert_eq!(
        selected,
        json!([vulture["id"]]),
        "the box selects the Vulture"
    );

    // Right-click a point: a move there.
    let (tx, ty) = (num(&vulture, "x") + 160.0, num(&vulture, "y") + 90.0);
    let p = b.js(&format!("return qsr.toClient({tx}, {ty})")).await;
    let move_frame = frame(&b).await;
    click(
        &b,
        p[0].as_f64().unwrap(),
        p[1].as_f64().unwrap(),
        MOUSE_BUTTON_RIGHT,
    )
    .await;
    let sent = b.js("return qsr.game.sent").await;
    assert_eq!(sent.as_array().unwrap().len(), 1, "{sent}");
    let mv = &sent[0];
    assert_eq!(mv["frame"].as_u64(), Some(move_frame));
    assert_eq!(mv["commands"][0]["type"], "move");
    assert!((num(&mv["commands"][0], "x") - tx).abs() <= 2.0, "{mv}");
    assert!((num(&mv["commands"][0], "y") - ty).abs() <= 2.0, "{mv}");
    pause(&b, false).await;

    // It moves there in the next frames.
    b.wait_for(
        &format!("return qsr.game.frame.frame >= {}", move_frame + 12),
        20,
        "twelve more frames",
    )
    .await;
    let now = units(&b).await;
    let v = now.iter().find(|u| u["id"] == vulture["id"]).unwrap();
    let d0 = (num(&vulture, "x") - tx).hypot(num(&vulture, "y") - ty);
    let d1 = (num(v, "x") - tx).hypot(num(v, "y") - ty);
    assert_eq!(v["order"], "move", "{v}");
    assert!(
        d1 < d0 - 20.0,
        "the Vulture did not move towards the point: {d0} → {d1}"
    );

    // A-click a Zergling once one is on screen.
    b.wait_for(
        "return qsr.unitsOnScreen().some(u => !u.own && u.inView && u.cx > 60 && u.cy > 60 && u.cx < 900 && u.cy < 600)",
        60,
        "a Zergling on screen",
    )
    .await;
    pause(&b, true).await;
    let us = units(&b).await;
    let ling = us
        .iter()
        .find(|u| u["own"] == false && u["inView"] == true)
        .unwrap()
        .clone();
    let attack_frame = frame(&b).await;
    key(&b, 'a').await;
    click(&b, num(&ling, "cx"), num(&ling, "cy"), MOUSE_BUTTON_LEFT).await;
    let sent = b.js("return qsr.game.sent").await;
    assert_eq!(sent.as_array().unwrap().len(), 2, "{sent}");
    assert_eq!(
        sent[1],
        json!({"frame": attack_frame, "commands": [{"type": "attack", "unit": vulture["id"], "target": ling["id"]}]})
    );
    pause(&b, false).await;

    // Mid-episode screenshot: units in their colours and their bars.
    b.wait_for(
        &format!("return qsr.game.frame.frame >= {}", attack_frame + 6),
        20,
        "six more frames",
    )
    .await;
    let shot = b.client.screenshot().await.unwrap();
    std::fs::write(dir.join("play.png"), &shot).unwrap();
    let colours = b.js("return qsr.COLORS").await;
    let img = decode_png(&shot);
    let own = count_colour(&img, hex(colours["own"].as_str().unwrap()));
    let enemy = count_colour(&img, hex(colours["enemy"].as_str().unwrap()));
    let hp = count_colour(&img, hex(colours["hp"][0].as_str().unwrap()));
    let ground = count_colour(&img, [0x1e, 0x2a, 0x1c]);
    eprintln!(
        "screenshot: {own} own-unit px, {enemy} enemy px, {hp} full-hp-bar px, {ground} lit ground px"
    );
    assert!(own >= 300, "the Vulture's box is not drawn ({own} px)");
    assert!(enemy >= 60, "no enemy box drawn ({enemy} px)");
    assert!(hp >= 40, "no hit point bars drawn ({hp} px)");
    assert!(ground >= 10_000, "the terrain is not drawn ({ground} px)");
    // The page fits the window (1280 × 800): nothing to scroll to.
    let fit = fits(&b).await;
    assert_eq!(
        fit["fits"], true,
        "the page is larger than the window: {fit}"
    );

    // Fast forward to the end.
    b.js("const s = document.getElementById('speed'); s.value = '16'; s.dispatchEvent(new Event('change')); return true").await;
    b.wait_for("return qsr.game.end", 60, "the end of the episode")
        .await;
    let sent = b.js("return qsr.game.sent").await;
    let end = b.js("return qsr.game.end").await;

    // Play again: an episode with no orders.
    b.client
        .find(fantoccini::Locator::Id("again"))
        .await
        .unwrap()
        .click()
        .await
        .unwrap();
    b.wait_for(
        "return qsr.game.end === null && qsr.game.frame",
        20,
        "the second episode",
    )
    .await;
    b.wait_for("return qsr.game.end", 60, "the end of the second episode")
        .await;
    let scores = b.js("return qsr.game.scores").await;
    assert_eq!(scores.as_array().unwrap().len(), 2, "{scores}");
    b.close().await;

    // The trace: two episodes, the person's commands exactly at the frames they answered.
    let path = rec.join("tester_kiting.trace.gz");
    let t = qsrmicro::trace::read_trace(&path).unwrap();
    assert_eq!(t.header.agent, "human:tester");
    assert_eq!(t.header.source, qsrmicro::trace::TraceSource::Human);
    assert_eq!(t.header.seed, 7);
    assert_eq!(t.episodes.len(), 2);
    let ep = &t.episodes[0];
    assert_eq!(ep.seed, qsrmicro::sim::episode_seed(7, 0));
    assert_eq!(ep.end.frames as u64, end["frames"].as_u64().unwrap());
    assert_eq!(ep.frames.len() as u64, end["frames"].as_u64().unwrap());
    let given: Vec<(u64, Vec<GameCommand>)> = ep
        .frames
        .iter()
        .filter(|f| !f.commands.is_empty())
        .map(|f| (f.obs.frame as u64, f.commands.clone()))
        .collect();
    let expected: Vec<(u64, Vec<GameCommand>)> = sent
        .as_array()
        .unwrap()
        .iter()
        .map(|s| {
            (
                s["frame"].as_u64().unwrap(),
                serde_json::from_value(s["commands"].clone()).unwrap(),
            )
        })
        .collect();
    assert_eq!(given, expected);
    assert!(t.episodes[1].frames.iter().all(|f| f.commands.is_empty()));

    // `train` takes it unchanged.
    let model = dir.join("model.json");
    let out = Command::new(BIN)
        .args([
            "train",
            "--traces",
            path.to_str().unwrap(),
            "--out",
            model.to_str().unwrap(),
        ])
        .args(["--search-iterations", "2", "--folds", "2"])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "train refused the trace: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(model.exists());

    // Watching the trace: the timeline jumps, the recorded orders show.
    let watch = Server::start_command("ui", &["--watch", path.to_str().unwrap(), "--speed", "0.5"]);
    let b = open_page(&watch.addr, &dir.join("profile-watch"), "return qsr.game.state && qsr.game.state.mode === 'watch' && qsr.game.timeline && qsr.game.frame", 20, "the replay").await;
    let lengths = b.js("return qsr.game.timeline.lengths").await;
    assert_eq!(
        lengths,
        json!([ep.frames.len(), t.episodes[1].frames.len()])
    );
    assert!(
        !b.js("return document.getElementById('timeline').hidden")
            .await
            .as_bool()
            .unwrap()
    );
    // Drag the timeline to just before the attack order.
    let to_frame = expected[1].0 - 2;
    b.js(&format!(
        "const s = document.getElementById('seek'); s.value = '{to_frame}'; s.dispatchEvent(new Event('input')); s.dispatchEvent(new Event('change')); return true"
    ))
    .await;
    b.wait_for(
        &format!(
            "return qsr.game.frame.frame >= {to_frame} && qsr.game.frame.frame <= {}",
            to_frame + 6
        ),
        20,
        "the jump",
    )
    .await;
    b.wait_for(
        "return qsr.ui.markers.some(m => m.kind === 'attack')",
        20,
        "the recorded attack's marker",
    )
    .await;
    let shot = b.client.screenshot().await.unwrap();
    std::fs::write(dir.join("watch.png"), &shot).unwrap();
    let img = decode_png(&shot);
    assert!(
        count_colour(&img, hex(colours["own"].as_str().unwrap())) >= 300,
        "the Vulture is drawn"
    );
    b.close().await;
}

/// Summary of a list of milliseconds: (count, mean, worst).
fn summary(v: &Value) -> (usize, f64, f64) {
    let xs: Vec<f64> = v
        .as_array()
        .unwrap()
        .iter()
        .filter_map(Value::as_f64)
        .collect();
    let n = xs.len();
    let mean = xs.iter().sum::<f64>() / n.max(1) as f64;
    (n, mean, xs.iter().cloned().fold(0.0, f64::max))
}

#[tokio::test(flavor = "current_thread")]
async fn fall_of_the_empire_with_60_units_at_fastest_reports_the_page_timing() {
    if !browser::available() {
        return;
    }
    let dir = out_dir("ui_browser_foe");
    // The largest bundled map with 30 Dragoons against 20 Zerglings and 10 Marines.
    let text = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("maps/fall_of_the_empire.json"),
    )
    .unwrap();
    let mut map: Value = serde_json::from_str(&text).unwrap();
    map["name"] = json!("fall_of_the_empire_60");
    map["players"][0]["units"] =
        json!([{"type": "Protoss_Dragoon", "count": 30, "region": "start"}]);
    map["players"][1]["units"] = json!([
        {"type": "Zerg_Zergling", "count": 20, "region": "group1"},
        {"type": "Terran_Marine", "count": 10, "region": "group2"}
    ]);
    map["triggers"] = json!([]);
    let file = dir.join("fall_of_the_empire_60.json");
    std::fs::write(&file, serde_json::to_string(&map).unwrap()).unwrap();
    let srv = Server::start_command("ui", &["--map", file.to_str().unwrap()]);
    let b = open_page(
        &srv.addr,
        &dir.join("profile"),
        "return qsr.game.state && qsr.game.state.map === 'fall_of_the_empire_60' && qsr.game.frame",
        20,
        "the map",
    )
    .await;
    let own = b
        .js("return qsr.unitsOnScreen().filter(u => u.own).length")
        .await;
    let most = b.js("return qsr.game.frame.units.length").await;
    // About eight seconds of the fight at Fastest.
    b.wait_for(
        "return qsr.game.frame.frame >= 190 || qsr.game.end",
        60,
        "190 frames",
    )
    .await;
    let shot = b.client.screenshot().await.unwrap();
    std::fs::write(dir.join("fall_of_the_empire.png"), &shot).unwrap();
    let perf = b
        .js("return {draw: qsr.perf.drawTimes, raf: qsr.perf.rafGaps, gaps: qsr.perf.frameGaps, units: qsr.game.frame.units.length}")
        .await;
    b.close().await;
    let (n, draw_mean, draw_worst) = summary(&perf["draw"]);
    let (_, raf_mean, raf_worst) = summary(&perf["raf"]);
    let (frames, gap_mean, gap_worst) = summary(&perf["gaps"]);
    let report = json!({
        "units_at_start": most, "units_at_end": perf["units"],
        "draws": n, "draw_ms_mean": draw_mean, "draw_ms_worst": draw_worst,
        "animation_frame_ms_mean": raf_mean, "animation_frame_ms_worst": raf_worst,
        "game_frames": frames, "game_frame_gap_ms_mean": gap_mean, "game_frame_gap_ms_worst": gap_worst,
    });
    std::fs::write(dir.join("perf.json"), report.to_string()).unwrap();
    eprintln!("page timing at Fastest, Fall of the Empire, 60 units: {report}");
    // The enemies are under the fog until the Dragoons see them.
    assert_eq!(
        own,
        json!(30),
        "the 30 Dragoons are on screen from the first frame"
    );
    assert!(
        n > 0 && frames > 100,
        "the page drew and the game ran: {report}"
    );
    let img = decode_png(&shot);
    assert!(
        count_colour(&img, hex("#2f8cff")) > 2000,
        "the Dragoons are drawn"
    );
}

/// Whether the page fits the window: nothing to scroll to (CSS px).
async fn fits(b: &Browser) -> Value {
    b.js("const d = document.documentElement; return {fits: d.scrollHeight <= innerHeight && d.scrollWidth <= innerWidth, height: d.scrollHeight, width: d.scrollWidth, window: [innerWidth, innerHeight]}").await
}

#[tokio::test(flavor = "current_thread")]
async fn spectating_the_kiting_model_draws_its_decision_overlay() {
    if !browser::available() {
        return;
    }
    let dir = out_dir("ui_browser_overlay");
    let model = Path::new(env!("CARGO_MANIFEST_DIR")).join("models/kiting.json.gz");
    let agent = format!("learned:{}", model.display());
    let srv = Server::start_command(
        "ui",
        &["--spectate", &agent, "--seed", "3", "--speed", "0.5"],
    );
    let b = open_page(&srv.addr, &dir.join("profile"), "return qsr.game.state && qsr.game.state.mode === 'spectate' && qsr.game.frame && qsr.game.frame.frame >= 40", 30, "the agent playing").await;
    // Once the Vulture's latest sampled decision is a move, pause and click it.
    b.wait_for(
        "const v = qsr.game.frame.units.find(u => u.type === 'Terran_Vulture'); const s = v && qsr.game.sampled.get(v.id); return s && s.candidates.length > 0 && s.picked",
        60,
        "a sampled move",
    )
    .await;
    pause(&b, true).await;
    // The camera on the Vulture (it has run from where it started).
    b.js("const v = qsr.game.frame.units.find(u => u.type === 'Terran_Vulture'); qsr.centreOn(v.x, v.y); return true").await;
    let vulture = vulture(&b).await;
    assert_eq!(vulture["inView"], true, "{vulture}");
    click(
        &b,
        num(&vulture, "cx"),
        num(&vulture, "cy"),
        MOUSE_BUTTON_LEFT,
    )
    .await;
    assert_eq!(
        b.js("return [...qsr.ui.selected]").await,
        json!([vulture["id"]])
    );
    // The panel is filled on the page's next animation frame after the click.
    let d = b
        .wait_for("const id = [...qsr.ui.selected][0]; const box = document.getElementById('decision'); return !box.hidden && {d: qsr.game.decisions.get(id), s: qsr.game.sampled.get(id), text: box.innerText}", 10, "the selected Vulture's decision panel")
        .await;
    let text = d["text"].as_str().unwrap();
    let action = d["d"]["action"].as_str().unwrap();
    assert!(
        text.contains(action) && text.contains("candidate points"),
        "{text}"
    );
    // Let the page draw the selection, then the picture.
    tokio::time::sleep(Duration::from_millis(300)).await;
    let shot = b.client.screenshot().await.unwrap();
    std::fs::write(dir.join("overlay.png"), &shot).unwrap();
    let fit = fits(&b).await;
    b.close().await;
    let colours_overlay = hex("#ff4dff");
    let img = decode_png(&shot);
    let overlay = count_colour(&img, colours_overlay);
    let candidates = count_colour(&img, hex("#b0b0b0"));
    let picked = count_colour(&img, [255, 255, 255]);
    eprintln!(
        "overlay screenshot: {overlay} overlay px, {candidates} candidate px, {picked} white px; decision {}; page {fit}",
        d["d"]
    );
    // Sector lines, rings, the nearest candidates and the action's name.
    assert!(overlay >= 400, "the overlay is not drawn ({overlay} px)");
    assert!(
        candidates >= 20,
        "no candidate points drawn ({candidates} px)"
    );
    assert_eq!(
        fit["fits"], true,
        "the page is larger than the window: {fit}"
    );
}

/// `ui --noise`: the page tells the person that their orders are being turned and by how
/// much, and unticking the Noise box announces a next episode without noise.
#[tokio::test(flavor = "current_thread")]
async fn a_person_playing_with_dart_noise_is_told_so_and_can_turn_it_off() {
    if !browser::available() {
        return;
    }
    let dir = out_dir("ui_browser_noise");
    let rec = dir.join("traces");
    let srv = recording_ui(
        &rec,
        "tester",
        &["--seed", "7", "--noise", "0.3", "--noise-turn", "45"],
    );
    let b = open_playing_page(&srv.addr, &dir).await;
    let on = b
        .wait_for(
            "const n = document.getElementById('noise-note'); return !n.hidden && {text: n.innerText, box: document.getElementById('noise-on').checked}",
            10,
            "the noise note",
        )
        .await;
    let text = on["text"].as_str().unwrap();
    assert!(
        text.contains("DART noise is on") && text.contains("0.3") && text.contains("±45°"),
        "{on}"
    );
    assert_eq!(on["box"], true, "{on}");
    b.client
        .find(fantoccini::Locator::Id("noise-on"))
        .await
        .unwrap()
        .click()
        .await
        .unwrap();
    let off = b
        .wait_for(
            "const t = document.getElementById('noise-note').innerText; return t.includes('From the next episode, no noise') && t",
            10,
            "the note on the next episode",
        )
        .await;
    assert!(
        off.as_str().unwrap().contains("DART noise is on"),
        "the episode in progress keeps its noise: {off}"
    );
    let fit = fits(&b).await;
    b.close().await;
    assert_eq!(
        fit["fits"], true,
        "the page is larger than the window: {fit}"
    );
}
