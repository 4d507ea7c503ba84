//! Speed of `imc_tool decode`/`encode` on the real DUNE log (60 730 packets):
//! frames to JSON Lines and JSON Lines back to frames, in memory.
#![allow(clippy::unwrap_used, missing_docs)]

use std::io::Read;
use std::time::Duration;

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use imc_ros2::imc::StreamDecoder;
use imc_ros2::imc::json::Catalogue;

fn log() -> Vec<u8> {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/fixtures/dune-lauv-simulator-plan/Data.lsf.gz"
    );
    let mut bytes = Vec::new();
    flate2::read::MultiGzDecoder::new(std::fs::File::open(path).unwrap())
        .read_to_end(&mut bytes)
        .unwrap();
    bytes
}

fn to_json(catalogue: &Catalogue, bytes: &[u8], out: &mut Vec<u8>) -> usize {
    let mut decoder = StreamDecoder::new();
    decoder.push(bytes);
    let mut n = 0;
    while let Some(frame) = decoder.next_frame() {
        let d = catalogue.decode(frame);
        catalogue.write_json(&d, out);
        out.push(b'\n');
        n += 1;
    }
    n
}

fn bench(c: &mut Criterion) {
    let bytes = log();
    let catalogue = Catalogue::new(None);
    let mut json = Vec::new();
    assert_eq!(to_json(&catalogue, &bytes, &mut json), 60_730);
    let text = String::from_utf8(json.clone()).unwrap();

    let mut group = c.benchmark_group("real_log");
    group.throughput(Throughput::Elements(60_730));
    group.bench_function("decode_to_json", |b| {
        let mut out = Vec::with_capacity(json.len());
        b.iter(|| {
            out.clear();
            to_json(&catalogue, &bytes, &mut out)
        })
    });
    group.bench_function("encode_from_json", |b| {
        let mut out = Vec::with_capacity(bytes.len());
        b.iter(|| {
            out.clear();
            for line in text.lines() {
                catalogue.encode_line(line, &mut out).unwrap();
            }
            assert_eq!(out.len(), bytes.len());
        })
    });
    group.finish();
}

criterion_group! {
    name = benches;
    config = Criterion::default()
        .sample_size(10)
        .warm_up_time(Duration::from_secs(1))
        .measurement_time(Duration::from_secs(5));
    targets = bench
}
criterion_main!(benches);
