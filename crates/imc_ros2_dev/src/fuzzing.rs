//! Fuzz entry points: each takes arbitrary bytes and runs one input-facing library
//! function on them. Used by the cargo-fuzz targets in `fuzz/`, by the in-tree random-input
//! driver (`examples/fuzz_driver.rs`, for machines without cargo-fuzz) and by regression
//! tests. None of them may panic, whatever the bytes, except where an oracle (a property
//! that must hold) is checked, as documented on the function.

use imc_ros2::formation::Mission;
use imc_ros2::imc::json::Catalogue;
use imc_ros2::imc::{StreamDecoder, decode_datagram};
use imc_ros2::ros::bridge::config::Limits;
use imc_ros2::ros::cdr::from_cdr_bytes;
use imc_ros2::ros::msg::PlanControl;

/// The first byte picks a chunk size (1-32); the rest goes into [`StreamDecoder`] whole
/// and in chunks. Oracle (the only panics here, on purpose): both runs give the same
/// frames, and every frame that decodes re-encodes to exactly its own bytes. The
/// `fuzz/` target `stream_decoder` checks the same.
pub fn stream_decoder(data: &[u8]) {
    let Some((&first, rest)) = data.split_first() else {
        return;
    };
    let _ = decode_datagram(rest);
    let whole = decode_chunked(rest, rest.len());
    let chunked = decode_chunked(rest, usize::from(first % 32) + 1);
    assert_eq!(whole, chunked, "one-shot and chunked decoding must agree");
}

fn decode_chunked(data: &[u8], chunk: usize) -> Vec<Vec<u8>> {
    let mut decoder = StreamDecoder::new();
    let mut frames = Vec::new();
    let mut take = |decoder: &mut StreamDecoder| {
        while let Some(frame) = decoder.next_frame() {
            let bytes = frame.bytes.to_vec();
            if let Ok(packet) = frame.decode() {
                let mut out = Vec::new();
                if packet.encode_in(frame.order, &mut out).is_err() {
                    panic!("a decoded packet must re-encode");
                }
                assert_eq!(out, bytes, "decode -> encode must be byte-identical");
            }
            frames.push(bytes);
        }
    };
    for c in data.chunks(chunk.max(1)) {
        decoder.push(c);
        take(&mut decoder);
    }
    decoder.finish();
    take(&mut decoder);
    frames
}

/// Bytes (as UTF-8, lossily) as one JSON line of `imc_tool encode`.
pub fn json_line(data: &[u8]) {
    let line = String::from_utf8_lossy(data);
    let mut out = Vec::new();
    let _ = Catalogue::new(None).encode_line(&line, &mut out);
}

/// Bytes (as UTF-8, lossily) as a formation mission file: parse, then validate.
pub fn mission_yaml(data: &[u8]) {
    let text = String::from_utf8_lossy(data);
    if let Ok(mission) = Mission::from_yaml(&text) {
        let _ = mission.validate();
    }
}

/// Bytes (as UTF-8, lossily) as a bridge `fence:` section: parse, resolve, then
/// the geometry on the area's own points. Oracle: a resolved area contains its
/// own vertices (polygon) or centre (circle), and a one-Goto plan at that point
/// passes the fence check.
pub fn fence_config(data: &[u8]) {
    use imc_ros2::ros::bridge::fence::{Area, FenceConfig, check_plan_fence};
    let text = String::from_utf8_lossy(data);
    let Ok(config) = serde_yaml::from_str::<FenceConfig>(&text) else {
        return;
    };
    let Ok(fence) = config.resolve() else {
        return;
    };
    let Some(area) = &fence.area else {
        return;
    };
    let own: Vec<imc_ros2::geo::Wgs84> = match area {
        Area::Circle { centre, .. } => vec![*centre],
        Area::Polygon { origin, vertices } => vertices
            .iter()
            .map(|v| imc_ros2::geo::displace(*origin, imc_ros2::geo::Ned::new(v[0], v[1], 0.0)))
            .collect(),
    };
    for (i, p) in own.iter().enumerate() {
        let _ = area.leg_inside(own[0], *p);
        let _ = area.depth_inside(imc_ros2::geo::Wgs84::new(-p.lat, p.lon, 0.0));
        if i == 0 {
            assert!(area.contains(*p), "an area contains its first point");
            let goto = imc_ros2::ros::msg::Maneuver::goto(imc_ros2::ros::msg::Goto {
                lat: p.lat,
                lon: p.lon,
                ..Default::default()
            });
            let pc = PlanControl {
                op: PlanControl::OP_START,
                plan_id: "f".into(),
                maneuver: vec![goto],
                ..Default::default()
            };
            let r = check_plan_fence(&pc, &fence, Some(*p));
            assert!(r.is_ok(), "a plan at the area's own point passes: {r:?}");
        }
    }
}

/// Bytes (as UTF-8, lossily, split at NUL bytes) as what this crate reads about a
/// keystore: the four SROS2 variables (`ROS_SECURITY_ENABLE`, `_STRATEGY`,
/// `_KEYSTORE`, `_ENCLAVE_OVERRIDE`) resolved to an enclave directory, and the
/// enclave and role arguments of `imc_tool keystore enclave` turned into a
/// certificate subject and permissions XML. (The enclave's PEM, p7s and XML files
/// themselves are parsed by RustDDS at start-up; `tests/ros_security.rs` feeds it
/// corrupted ones.) Oracles: a resolved enclave directory lies inside the keystore's
/// `enclaves/`; the permissions of an accepted enclave name and role are well-formed
/// XML whose subject is the enclave's `CN` and which ends with `<default>DENY`.
pub fn keystore_inputs(data: &[u8]) {
    use imc_ros2::ros::security::keystore::{EnclaveRole, permissions_xml, subject_cn};
    use imc_ros2::ros::security::{SecurityEnv, SecurityPlan, check_enclave, resolve};
    let text = String::from_utf8_lossy(data);
    let mut parts = text.split('\0').map(|s| s.to_string());
    let mut next = || parts.next();
    let env = SecurityEnv {
        enable: next(),
        strategy: next(),
        keystore: next(),
        enclave_override: next(),
    };
    let role = next().unwrap_or_default();
    for built in [true, false] {
        if let Ok(SecurityPlan::Enclave { dir }) = resolve(&env, built, |_| Vec::new()) {
            let ks = env.keystore.as_deref().unwrap_or_default().trim();
            let root = std::path::Path::new(ks).join("enclaves");
            assert!(
                dir.starts_with(&root),
                "{} outside {}",
                dir.display(),
                root.display()
            );
        }
    }
    let enclave = env.enclave_override.unwrap_or_default();
    let (Ok(()), Ok(role)) = (check_enclave(&enclave), role.parse::<EnclaveRole>()) else {
        return;
    };
    let cn = subject_cn(&enclave);
    let xml = permissions_xml(&enclave, role, "2020-01-01T00:00:00", "2030-01-01T00:00:00");
    let mut reader = quick_xml::Reader::from_str(&xml);
    loop {
        match reader.read_event() {
            Ok(quick_xml::events::Event::Eof) => break,
            Ok(_) => {}
            Err(e) => panic!("permissions of {enclave:?} are not XML: {e}"),
        }
    }
    assert!(xml.contains(&format!("<subject_name>CN={cn}</subject_name>")));
    assert!(xml.trim_end().ends_with("</dds>") && xml.contains("<default>DENY</default>"));
}

/// Bytes as the CDR of a ROS `PlanControl` request, then the bridge's validation.
pub fn ros_request(data: &[u8]) {
    if let Ok(request) = from_cdr_bytes::<PlanControl>(data) {
        let _ = imc_ros2::ros::bridge::validate::check_plan_control(&request, &Limits::default());
    }
}
