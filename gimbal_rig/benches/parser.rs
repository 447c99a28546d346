//! The Dynamixel status parser on a worst-case feed (a run of `FF` bytes, each a header
//! candidate), against the algorithm it replaced (kept below as the reference: a
//! `Vec::remove(0)` / `drain` at the front of the buffer per resynchronisation, quadratic).
//! `cargo bench -p gimbal_rig --bench parser` prints both; the ratio grows with the feed.

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use gimbal_rig::dynamixel::{checksum, Parser};

/// The parser before the hardening (resynchronisation by removing from the front).
#[derive(Default)]
struct OldParser {
    buf: Vec<u8>,
}

impl OldParser {
    fn feed(&mut self, bytes: &[u8]) {
        self.buf.extend_from_slice(bytes);
    }

    fn next_packet(&mut self) -> Option<(u8, usize)> {
        loop {
            let start = (0..self.buf.len().saturating_sub(1))
                .find(|&i| self.buf[i] == 0xFF && self.buf[i + 1] == 0xFF);
            let Some(start) = start else {
                let keep = usize::from(self.buf.last() == Some(&0xFF));
                self.buf.drain(..self.buf.len() - keep);
                return None;
            };
            if start > 0 {
                self.buf.drain(..start);
            }
            if self.buf.len() < 4 {
                return None;
            }
            if self.buf[2] == 0xFF {
                self.buf.remove(0);
                continue;
            }
            let len = self.buf[3] as usize;
            if len < 2 {
                self.buf.drain(..2);
                continue;
            }
            let total = 4 + len;
            if self.buf.len() < total {
                return None;
            }
            if checksum(&self.buf[2..total - 1]) != self.buf[total - 1] {
                self.buf.remove(0);
                return Some((self.buf[1], 0));
            }
            let id = self.buf[2];
            self.buf.drain(..total);
            return Some((id, total));
        }
    }
}

fn bench(c: &mut Criterion) {
    let mut g = c.benchmark_group("dynamixel_ff_run");
    g.sample_size(10);
    for kib in [16usize, 64] {
        let feed = vec![0xFFu8; kib * 1024];
        g.bench_with_input(BenchmarkId::new("cursor", kib), &feed, |b, f| {
            b.iter(|| {
                let mut p = Parser::default();
                p.feed(f);
                while p.next_packet().is_some() {}
                p.pending()
            })
        });
        g.bench_with_input(BenchmarkId::new("old_remove_front", kib), &feed, |b, f| {
            b.iter(|| {
                let mut p = OldParser::default();
                p.feed(f);
                while p.next_packet().is_some() {}
                p.buf.len()
            })
        });
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
