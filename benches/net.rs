//! The bot's round trip over loopback TCP with the real `serve`/`bot` code path: the
//! server sends a Fall-of-the-Empire frame, the bot rebuilds the observation, the
//! `expert` agent decides, the commands come back (target: p99 under 2 ms per frame; the
//! p99 itself is in `qsrmicro serve --json`'s `round_trip_us`).

use criterion::{Criterion, criterion_group, criterion_main};
use qsrmicro::agents::{EpisodeInfo, by_name};
use qsrmicro::net::convert::{frame_of, observation_of};
use qsrmicro::protocol::{AsyncMessageReader, AsyncMessageWriter, Commands, Message};
use qsrmicro::sim::{Episode, Scenario};
use std::path::Path;
use std::sync::Arc;
use tokio::io::{BufReader, BufWriter};
use tokio::net::{TcpListener, TcpStream};

fn runtime() -> tokio::runtime::Runtime {
    tokio::runtime::Builder::new_current_thread()
        .enable_all()
        .build()
        .unwrap()
}

fn round_trip(c: &mut Criterion) {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("maps/fall_of_the_empire.json");
    let s = Scenario::load(&path).unwrap();
    // A frame from the middle of a fight (builtin on both sides up to frame 300).
    let mut ep = Episode::new(&s, 1);
    let (mut a, mut b) = (by_name("builtin").unwrap(), by_name("builtin").unwrap());
    let (mut c0, mut c1) = (Vec::new(), Vec::new());
    while ep.frame() < 300 && ep.result().is_none() {
        c0.clear();
        c1.clear();
        a.act(&ep.observe(0), &mut c0);
        b.act(&ep.observe(1), &mut c1);
        ep.step([&c0, &c1]);
    }
    let frame = Message::Frame(frame_of(&ep.observe(0)));
    let map = Arc::clone(s.map());

    let rt = runtime();
    let listener = rt.block_on(TcpListener::bind("127.0.0.1:0")).unwrap();
    let addr = listener.local_addr().unwrap();
    // The bot, on its own thread and runtime, as `qsrmicro bot` runs it.
    std::thread::spawn(move || {
        runtime().block_on(async move {
            let stream = TcpStream::connect(addr).await.unwrap();
            stream.set_nodelay(true).unwrap();
            let (r, w) = stream.into_split();
            let mut reader = AsyncMessageReader::new(BufReader::new(r));
            let mut writer = AsyncMessageWriter::new(BufWriter::new(w));
            let mut agent = by_name("expert").unwrap();
            agent.start_episode(&EpisodeInfo {
                map: &map,
                player: 0,
                seed: 1,
                index: 0,
            });
            let mut cmds = Vec::new();
            while let Ok(Some(Ok(Message::Frame(f)))) = reader.read().await {
                let n = f.frame;
                let obs = observation_of(f, 0, &map);
                cmds.clear();
                agent.act(&obs, &mut cmds);
                let msg = Message::Commands(Commands {
                    frame: n,
                    commands: cmds.clone(),
                });
                if writer.write(&msg).await.is_err() {
                    break;
                }
            }
        })
    });
    let (stream, _) = rt.block_on(listener.accept()).unwrap();
    stream.set_nodelay(true).unwrap();
    let (r, w) = stream.into_split();
    let mut reader = AsyncMessageReader::new(BufReader::new(r));
    let mut writer = AsyncMessageWriter::new(BufWriter::new(w));
    c.bench_function("net/frame_to_commands_fall_of_the_empire_expert", |bench| {
        bench.iter(|| {
            rt.block_on(async {
                writer.write(&frame).await.unwrap();
                match reader.read().await {
                    Ok(Some(Ok(Message::Commands(c)))) => c,
                    other => panic!("{other:?}"),
                }
            })
        })
    });
}

criterion_group!(benches, round_trip);
criterion_main!(benches);
