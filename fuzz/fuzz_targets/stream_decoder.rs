//! Fuzz the IMC stream decoder: arbitrary bytes in arbitrary chunks must never panic,
//! chunking must not change the result, and every frame that decodes must re-encode
//! to exactly its own bytes.
#![no_main]

use imc_ros2::imc::{StreamDecoder, decode_datagram};
use libfuzzer_sys::fuzz_target;

fn run(data: &[u8], chunk: usize) -> (Vec<Vec<u8>>, usize) {
    let mut dec = StreamDecoder::new();
    let mut frames = Vec::new();
    let mut errors = 0;
    for c in data.chunks(chunk.max(1)) {
        dec.push(c);
        while let Some(frame) = dec.next_frame() {
            let bytes = frame.bytes.to_vec();
            match frame.decode() {
                Ok(packet) => {
                    let mut out = Vec::new();
                    packet
                        .encode_in(frame.order, &mut out)
                        .expect("a decoded packet fits");
                    assert_eq!(out, bytes, "decode -> encode must be byte-identical");
                }
                Err(_) => errors += 1,
            }
            frames.push(bytes);
        }
    }
    dec.finish();
    while let Some(frame) = dec.next_frame() {
        if frame.decode().is_err() {
            errors += 1;
        }
        frames.push(frame.bytes.to_vec());
    }
    assert_eq!(dec.buffered(), 0);
    (frames, errors)
}

fuzz_target!(|data: &[u8]| {
    let Some((&first, rest)) = data.split_first() else {
        return;
    };
    let _ = decode_datagram(rest);
    let whole = run(rest, rest.len());
    let chunked = run(rest, usize::from(first % 32) + 1);
    assert_eq!(whole, chunked, "one-shot and chunked decoding must agree");
});
