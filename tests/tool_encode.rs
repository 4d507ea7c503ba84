//! `imc_tool encode` errors: each names the line and the field, nothing is
//! written for a bad line, the exit status tells, `--stop-on-error` stops.
#![allow(clippy::unwrap_used)]

mod tool_support;

use tool_support::*;

/// A good line (the golden PlanControl STOP request) and variants of it.
const GOOD: &str = r#"{"timestamp":1700000000.0,"src":16385,"src_ent":255,"dst":209,"dst_ent":255,"id":559,"msg":"PlanControl","fields":{"type":"REQUEST","op":"STOP","request_id":8,"plan_id":"","flags":0,"arg":null,"info":""}}"#;

fn variant(from: &str, to: &str) -> String {
    assert!(GOOD.contains(from), "{from}");
    GOOD.replacen(from, to, 1)
}

fn goto_arg(lat: &str) -> String {
    variant(
        "\"arg\":null",
        &format!(
            r#""arg":{{"msg":"PlanSpecification","fields":{{"plan_id":"p","description":"","vnamespace":"","variables":[],"start_man_id":"g","maneuvers":[{{"msg":"PlanManeuver","fields":{{"maneuver_id":"g","data":{{"msg":"Goto","fields":{{"timeout":0,"lat":{lat},"lon":0,"z":0,"z_units":"DEPTH","speed":1,"speed_units":"METERS_PS","roll":0,"pitch":0,"yaw":0,"custom":""}}}},"start_actions":[],"end_actions":[]}}}}],"transitions":[],"start_actions":[],"end_actions":[]}}}}"#
        ),
    )
}

#[test]
fn errors_name_line_and_field_and_skip_only_bad_lines() {
    let cases: Vec<(String, &str)> = vec![
        (
            variant("\"request_id\":8", "\"request_id\":70000"),
            "fields.request_id: 70000 out of range for uint16_t",
        ),
        (
            variant("\"op\":\"STOP\"", "\"op\":\"HALT\""),
            "fields.op: unknown value name \"HALT\"",
        ),
        (variant(",\"info\":\"\"", ""), "fields.info: missing"),
        (
            variant("\"flags\":0", "\"flags\":0,\"extra\":1"),
            "fields.extra: unknown key",
        ),
        (
            variant("\"msg\":\"PlanControl\"", "\"msg\":\"Goto\""),
            "msg: id 559 is PlanControl, not \"Goto\"",
        ),
        (
            variant("\"src\":16385", "\"src\":-1"),
            "src: -1 out of range",
        ),
        (
            variant("\"timestamp\":1700000000.0", "\"timestamp\":\"soon\""),
            "timestamp: expected a number",
        ),
        ("{\"timestamp\": 1,".to_owned(), "(line): not valid JSON"),
        (
            goto_arg("\"north\""),
            "fields.arg.maneuvers[0].data.lat: expected a number",
        ),
        (
            variant("\"plan_id\":\"\"", "\"plan_id\":{\"bytes_b64\":\"%%\"}"),
            "fields.plan_id: invalid base64",
        ),
    ];
    let good_frame = run_ok(&["encode"], GOOD.as_bytes());
    let nested_ok = run_ok(&["encode"], goto_arg("0.7").as_bytes());
    assert!(nested_ok.len() > good_frame.len());
    // Good lines around every bad one, and a blank line that is ignored.
    let mut input = format!("{GOOD}\n\n");
    for (line, _) in &cases {
        input.push_str(line);
        input.push('\n');
        input.push_str(GOOD);
        input.push('\n');
    }
    let output = run(&["encode"], input.as_bytes());
    assert_eq!(output.status.code(), Some(1));
    let stderr = String::from_utf8(output.stderr).unwrap();
    for (i, (_, expected)) in cases.iter().enumerate() {
        // Line 1 good, 2 blank, then bad lines at 3, 5, 7, ...
        let want = format!("line {}: {expected}", 3 + 2 * i);
        assert!(stderr.contains(&want), "{want:?} not in:\n{stderr}");
    }
    assert!(stderr.contains(&format!("{} of", cases.len())), "{stderr}");
    assert_eq!(output.stdout, good_frame.repeat(cases.len() + 1));
}

#[test]
fn stop_on_error_stops_at_the_first_bad_line() {
    let bad = variant("\"request_id\":8", "\"request_id\":\"x\"");
    let input = format!("{GOOD}\n{bad}\n{GOOD}\n");
    let output = run(&["encode", "--stop-on-error"], input.as_bytes());
    assert_eq!(output.status.code(), Some(1));
    let stderr = String::from_utf8(output.stderr).unwrap();
    assert!(
        stderr.contains("line 2: fields.request_id: expected an integer"),
        "{stderr}"
    );
    assert_eq!(output.stdout, run_ok(&["encode"], GOOD.as_bytes()));
}

#[test]
fn output_file_gzip_by_name() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("out.lsf.gz");
    let input = format!("{GOOD}\n{GOOD}\n");
    run_ok(&["encode", "-o", path.to_str().unwrap()], input.as_bytes());
    let written = std::fs::read(&path).unwrap();
    assert_eq!(&written[..2], &[0x1f, 0x8b]);
    // decode reads it back (gzip detected) to the same two packets.
    let lines = json_lines(&run_ok(&["decode", "-q", path.to_str().unwrap()], b""));
    assert_eq!(lines.len(), 2);
    assert_eq!(lines[0]["fields"]["request_id"], 8);
}
