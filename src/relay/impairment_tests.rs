//! Unit tests of the impairment model on a virtual clock.
#![allow(clippy::unwrap_used)]

use super::*;

const MS: Duration = Duration::from_millis(1);

fn udp() -> ImpairmentConfig {
    ImpairmentConfig::new(Transport::Udp)
}

fn tcp() -> ImpairmentConfig {
    ImpairmentConfig::new(Transport::Tcp)
}

/// Offer `n` datagrams of 10 bytes, one per millisecond; all deliveries.
fn run(model: &mut Impairment, n: u64) -> Vec<(Duration, Vec<u8>)> {
    (0..n)
        .flat_map(|i| model.schedule(MS * i as u32, &i.to_le_bytes()))
        .collect()
}

#[test]
fn no_impairment_passes_everything_at_once() {
    let mut m = Impairment::new(udp(), 1).unwrap();
    let out = m.schedule(MS * 5, b"abc");
    assert_eq!(out, vec![(MS * 5, b"abc".to_vec())]);
    assert_eq!(m.counters().forwarded, 1);
    assert_eq!(m.counters().forwarded_bytes, 3);
}

#[test]
fn delay_and_jitter_stay_in_bounds_and_spread() {
    let mut c = udp();
    c.delay = MS * 100;
    c.jitter = MS * 50;
    let mut m = Impairment::new(c, 7).unwrap();
    let mut min = Duration::MAX;
    let mut max = Duration::ZERO;
    for i in 0..5000u32 {
        let now = MS * i;
        let out = m.schedule(now, b"x");
        assert_eq!(out.len(), 1);
        let d = out[0].0 - now;
        assert!(d >= MS * 50 && d <= MS * 150, "{d:?}");
        min = min.min(d);
        max = max.max(d);
    }
    // Uniform over 100 ms: 5000 samples reach both ends within a few ms.
    assert!(min < MS * 55 && max > MS * 145, "{min:?} {max:?}");
}

#[test]
fn jitter_larger_than_delay_never_goes_negative() {
    let mut c = udp();
    c.delay = MS * 10;
    c.jitter = MS * 50;
    let mut m = Impairment::new(c, 3).unwrap();
    for i in 0..1000u32 {
        let now = MS * (1000 + i);
        assert!(m.schedule(now, b"x")[0].0 >= now);
    }
}

#[test]
fn loss_rate_within_tolerance_and_seed_repeats() {
    let mut c = udp();
    c.loss = 0.05;
    let mut a = Impairment::new(c.clone(), 42).unwrap();
    let out_a = run(&mut a, 20_000);
    let lost = a.counters().dropped;
    // Binomial(20000, 0.05): mean 1000, sd ~31; 5 sd either side.
    assert!((845..=1155).contains(&lost), "{lost}");
    assert_eq!(out_a.len() as u64, 20_000 - lost);
    let mut b = Impairment::new(c.clone(), 42).unwrap();
    assert_eq!(run(&mut b, 20_000), out_a, "same seed, same run");
    let mut other = Impairment::new(c, 43).unwrap();
    assert_ne!(run(&mut other, 20_000), out_a, "another seed, another run");
}

#[test]
fn duplication_sends_identical_copies() {
    let mut c = udp();
    c.duplicate = 0.1;
    let mut m = Impairment::new(c, 5).unwrap();
    let out = run(&mut m, 10_000);
    let dups = m.counters().duplicated;
    assert!((850..=1150).contains(&dups), "{dups}");
    assert_eq!(out.len() as u64, 10_000 + dups);
    assert_eq!(m.counters().forwarded, 10_000 + dups);
    let pairs = out.windows(2).filter(|w| w[0] == w[1]).count() as u64;
    assert_eq!(pairs, dups);
}

#[test]
fn reordering_lets_later_datagrams_overtake() {
    let mut c = udp();
    c.reorder = 0.02;
    c.reorder_hold = MS * 20;
    let mut m = Impairment::new(c, 9).unwrap();
    let mut out = run(&mut m, 10_000);
    let held = m.counters().reordered;
    assert!((140..=260).contains(&held), "{held}");
    // Sort by delivery time (stable, as a timer wheel would): sequence numbers out of order.
    out.sort_by_key(|(at, _)| *at);
    let seq: Vec<u64> = out
        .iter()
        .map(|(_, b)| u64::from_le_bytes(b.as_slice().try_into().unwrap()))
        .collect();
    let inversions = seq.windows(2).filter(|w| w[0] > w[1]).count() as u64;
    assert!(inversions > 0 && inversions <= held, "{inversions} {held}");
    assert_eq!(seq.len(), 10_000);
}

#[test]
fn cut_windows_drop_everything_inside_only() {
    let mut c = udp();
    c.cuts = vec![Cut {
        start: MS * 100,
        length: MS * 50,
    }];
    let mut m = Impairment::new(c, 1).unwrap();
    for i in 0..300u32 {
        let out = m.schedule(MS * i, b"x");
        let inside = (100..150).contains(&i);
        assert_eq!(out.is_empty(), inside, "t = {i} ms");
    }
    assert_eq!(m.counters().cut, 50);
    assert!(m.cut_active(MS * 100) && m.cut_active(MS * 149));
    assert!(!m.cut_active(MS * 99) && !m.cut_active(MS * 150));
}

#[test]
fn tcp_corruption_flips_bytes_never_length_and_keeps_order() {
    let mut c = tcp();
    c.corrupt = 0.01;
    c.delay = MS * 100;
    c.jitter = MS * 80;
    // TCP ignores the datagram-only impairments.
    c.loss = 0.5;
    c.duplicate = 0.5;
    c.reorder = 0.5;
    let mut m = Impairment::new(c, 11).unwrap();
    let chunk = vec![0u8; 1000];
    let mut last = Duration::ZERO;
    let mut flipped = 0u64;
    for i in 0..200u32 {
        let out = m.schedule(MS * i, &chunk);
        assert_eq!(out.len(), 1);
        let (at, data) = &out[0];
        assert_eq!(data.len(), chunk.len());
        assert!(*at >= last, "order kept");
        last = *at;
        // One bit per corrupted byte.
        flipped += data.iter().map(|b| u64::from(b.count_ones())).sum::<u64>();
    }
    let c = m.counters();
    assert_eq!(flipped, c.corrupted);
    // Binomial(200000, 0.01): mean 2000, sd ~44.
    assert!((1780..=2220).contains(&c.corrupted), "{}", c.corrupted);
    assert_eq!((c.dropped, c.duplicated, c.reordered), (0, 0, 0));
}

#[test]
fn tcp_stall_delays_the_rest_of_the_stream() {
    let mut c = tcp();
    c.stall = 0.01;
    c.stall_for = Duration::from_secs(2);
    let mut m = Impairment::new(c, 4).unwrap();
    let mut last = Duration::ZERO;
    let mut stalled_seen = false;
    for i in 0..2000u32 {
        let now = MS * i;
        let (at, _) = m.schedule(now, b"abc")[0].clone();
        assert!(at >= last);
        stalled_seen |= at >= now + Duration::from_secs(1);
        last = at;
    }
    assert!(m.counters().stalls > 0 && stalled_seen);
}

#[test]
fn reset_stream_forgets_the_old_stream_order() {
    let mut c = tcp();
    c.stall = 1.0;
    c.stall_for = Duration::from_secs(2);
    let mut m = Impairment::new(c, 4).unwrap();
    assert_eq!(
        m.schedule(Duration::ZERO, b"a")[0].0,
        Duration::from_secs(2)
    );
    let mut c = m.config().clone();
    c.stall = 0.0;
    let mut m2 = Impairment::new(c, 4).unwrap();
    m2.schedule(Duration::ZERO, b"a");
    m2.reset_stream();
    assert_eq!(m2.schedule(MS, b"b")[0].0, MS);
}

#[test]
fn bad_probabilities_are_rejected() {
    for bad in [-0.1, 1.5, f64::NAN] {
        let mut c = udp();
        c.loss = bad;
        assert!(Impairment::new(c, 0).is_err());
    }
}
