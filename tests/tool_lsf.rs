//! `imc::lsf`: LsfWriter output (plain and gzip) read back by LsfReader, gzip
//! detected by content, packets and frames, a log cut short.
#![allow(clippy::unwrap_used)]

mod tool_support;

use std::ops::ControlFlow;

use imc_ros2::imc::lsf::{Compression, LsfError, LsfReader, LsfWriter};
use imc_ros2::imc::*;
use tool_support::*;

fn packets() -> Vec<Packet> {
    (0..50u16)
        .map(|i| {
            let header = Header {
                timestamp: 1_700_000_000.0 + f64::from(i) * 0.05,
                src: 0x00D1,
                src_ent: 5,
                ..Header::default()
            };
            if i % 2 == 0 {
                Packet::new(
                    header,
                    EstimatedState {
                        x: f32::from(i),
                        ..Default::default()
                    },
                )
            } else {
                Packet::new(header, Heartbeat {})
            }
        })
        .collect()
}

#[test]
fn writer_and_reader_agree_plain_and_gzip() {
    for compression in [Compression::None, Compression::Gzip] {
        let mut writer = LsfWriter::new(Vec::new(), compression);
        for p in packets() {
            writer.write_packet(&p).unwrap();
        }
        assert_eq!(writer.frames_written(), 50);
        let bytes = writer.finish().unwrap();
        assert_eq!(
            bytes.starts_with(&[0x1f, 0x8b]),
            compression == Compression::Gzip
        );
        let read: Vec<Packet> = LsfReader::new(&bytes[..])
            .unwrap()
            .map(|r| r.unwrap())
            .collect();
        assert_eq!(read, packets());
    }
}

#[test]
fn create_picks_gzip_from_the_name_and_frames_match_the_real_log() {
    let dir = tempfile::tempdir().unwrap();
    let original = log_bytes();
    let frames = frames_of(&original);
    for name in ["Data.lsf", "Data.lsf.gz"] {
        let path = dir.path().join(name);
        let mut writer = LsfWriter::create(&path).unwrap();
        for f in &frames {
            writer.write_frame(f).unwrap();
        }
        writer.flush().unwrap();
        writer.finish().unwrap();
        let mut reader = LsfReader::open(&path).unwrap();
        let mut again = Vec::new();
        reader
            .for_each_frame(|frame| {
                again.extend_from_slice(frame.bytes);
                ControlFlow::Continue(())
            })
            .unwrap();
        assert!(again == original, "{name}");
        assert_eq!(reader.stats().packets, 60_730);
    }
    assert!(
        std::fs::metadata(dir.path().join("Data.lsf.gz"))
            .unwrap()
            .len()
            < std::fs::metadata(dir.path().join("Data.lsf"))
                .unwrap()
                .len()
                / 2
    );
}

#[test]
fn the_real_log_reads_as_packets() {
    let reader = LsfReader::open(log_path()).unwrap();
    let mut count = 0;
    let mut states = 0;
    for packet in reader {
        let packet = packet.unwrap();
        count += 1;
        if let Message::EstimatedState(s) = &packet.message {
            assert!(s.lat.to_degrees() > 41.0);
            states += 1;
        }
    }
    assert_eq!((count, states), (60_730, 900));
}

#[test]
fn a_gzip_log_cut_short_gives_its_packets_then_an_io_error() {
    let mut writer = LsfWriter::new(Vec::new(), Compression::Gzip);
    let frames = frames_of(&log_bytes());
    for f in &frames[..5000] {
        writer.write_frame(f).unwrap();
    }
    let bytes = writer.finish().unwrap();
    let cut = &bytes[..bytes.len() / 2];
    let results: Vec<_> = LsfReader::new(cut).unwrap().collect();
    let (ok, err): (Vec<_>, Vec<_>) = results.into_iter().partition(|r| r.is_ok());
    assert!(ok.len() > 1000 && ok.len() < 5000, "{}", ok.len());
    assert_eq!(err.len(), 1);
    assert!(matches!(err[0], Err(LsfError::Io(_))));
}

#[test]
fn a_plain_log_cut_inside_a_frame_keeps_the_whole_frames() {
    let frames = frames_of(&log_bytes());
    let mut bytes: Vec<u8> = frames[..100].concat();
    bytes.extend_from_slice(&frames[100][..10]);
    let mut reader = LsfReader::new(&bytes[..]).unwrap();
    let mut n = 0;
    reader
        .for_each_frame(|_| {
            n += 1;
            ControlFlow::Continue(())
        })
        .unwrap();
    assert_eq!(n, 100);
    assert_eq!(reader.stats().resync_bytes, 10);
    assert_eq!(reader.trailing_bytes(), 0);
}
