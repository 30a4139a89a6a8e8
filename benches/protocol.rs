//! Wire protocol costs: encoding and decoding a typical frame, and a frame → commands round
//! trip over loopback TCP (the budget is p99 under 2 ms per frame).

use criterion::{Criterion, criterion_group, criterion_main};
use qsrmicro::game::{Command, Order, Score, UnitState, UnitType};
use qsrmicro::protocol::{
    Commands, FrameUpdate, Message, MessageReader, MessageWriter, decode_line, encode_line,
};
use std::hint::black_box;
use std::io::BufReader;
use std::net::{TcpListener, TcpStream};

/// A Fall-of-the-Empire-sized frame: 4 Dragoons and 20 enemies.
fn frame(n: u32) -> Message {
    let units = (0..24)
        .map(|i| UnitState {
            id: i,
            unit_type: if i < 4 {
                UnitType::ProtossDragoon
            } else {
                UnitType::ZergHydralisk
            },
            player: u8::from(i >= 4),
            x: 100 + 13 * i as i32,
            y: 200 + 7 * i as i32,
            vx: 1.25,
            vy: -3.5,
            angle: 1.0 + f64::from(i) * 0.1,
            hp: 80,
            shields: 40,
            cooldown: 5,
            attacking: i % 3 == 0,
            order: Order::AttackUnit,
            order_target: Some(i + 4),
            order_position: None,
            visible: true,
        })
        .collect();
    Message::Frame(FrameUpdate {
        frame: n,
        units,
        score: Score::default(),
    })
}

fn commands(n: u32) -> Message {
    Message::Commands(Commands {
        frame: n,
        commands: (0..4)
            .map(|u| Command::Move {
                unit: u,
                x: 300,
                y: 400,
            })
            .collect(),
    })
}

fn codec(c: &mut Criterion) {
    let f = frame(1);
    let line = encode_line(&f);
    c.bench_function("encode frame (24 units)", |b| {
        b.iter(|| encode_line(black_box(&f)))
    });
    c.bench_function("decode frame (24 units)", |b| {
        b.iter(|| decode_line(1, black_box(&line[..line.len() - 1])).unwrap())
    });
}

fn loopback(c: &mut Criterion) {
    let listener = TcpListener::bind("127.0.0.1:0").unwrap();
    let addr = listener.local_addr().unwrap();
    // The "bot": answers every frame with four moves.
    std::thread::spawn(move || {
        let (s, _) = listener.accept().unwrap();
        s.set_nodelay(true).unwrap();
        let mut w = MessageWriter::new(s.try_clone().unwrap());
        for m in MessageReader::new(BufReader::new(s)) {
            match m {
                Ok(Ok(Message::Frame(f))) => w.write(&commands(f.frame)).unwrap(),
                _ => return,
            }
        }
    });
    let s = TcpStream::connect(addr).unwrap();
    s.set_nodelay(true).unwrap();
    let mut w = MessageWriter::new(s.try_clone().unwrap());
    let mut r = MessageReader::new(BufReader::new(s));
    let mut n = 0;
    // The figure is a percentile, which criterion does not report: 10 000 round
    // trips first, with p50 / p99 / max printed.
    let mut lat: Vec<std::time::Duration> = (0..10_000)
        .map(|_| {
            n += 1;
            let t = std::time::Instant::now();
            w.write(&frame(n)).unwrap();
            black_box(r.read().unwrap().unwrap().unwrap());
            t.elapsed()
        })
        .collect();
    lat.sort();
    eprintln!(
        "loopback frame -> commands round trip over 10000: p50 {:?} p99 {:?} max {:?}",
        lat[lat.len() / 2],
        lat[lat.len() * 99 / 100],
        lat[lat.len() - 1]
    );
    c.bench_function("loopback frame -> commands round trip", |b| {
        b.iter(|| {
            n += 1;
            w.write(&frame(n)).unwrap();
            r.read().unwrap().unwrap().unwrap()
        })
    });
}

criterion_group!(benches, codec, loopback);
criterion_main!(benches);
