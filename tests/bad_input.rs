//! Bad input (SPEC section 5): every class gets one clear error on a single line of stderr that
//! names the file, the line and the field; a non-zero exit code; never a panic.

mod common;
use std::path::Path;
use std::process::{Command, Output};

fn consist(args: &[&str], cwd: &Path) -> Output {
    Command::new(env!("CARGO_BIN_EXE_consist")).args(args).current_dir(cwd).output().expect("run consist")
}

/// Run `consist <cmd> <file>` on `yaml` and check the error: exit code, one line, `file:line:`,
/// the field path (when given) and the words that say what is wrong.
fn expect_error(cmd: &str, yaml: &str, line: usize, field: Option<&str>, words: &[&str]) -> String {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("bad.yaml");
    std::fs::write(&file, yaml).unwrap();
    let file_s = file.to_str().unwrap();
    let out_dir = dir.path().join("out");
    let out = if cmd == "run" {
        consist(&["run", file_s, "--out", out_dir.to_str().unwrap()], dir.path())
    } else {
        consist(&[cmd, file_s], dir.path())
    };
    let stderr = String::from_utf8_lossy(&out.stderr).into_owned();
    let code = out.status.code();
    assert!(code.is_some() && code != Some(0), "exit code {code:?}, stderr: {stderr}");
    assert_ne!(code, Some(101), "consist panicked: {stderr}");
    assert!(!stderr.contains("panicked"), "{stderr}");
    let msg = stderr.trim_end();
    assert_eq!(msg.lines().count(), 1, "the error must be a single line: {msg:?}");
    assert!(msg.starts_with(&format!("error: {file_s}:{line}:")), "expected `{file_s}:{line}:` in {msg:?}");
    if let Some(f) = field {
        assert!(msg.contains(&format!("field `{f}`")), "expected field `{f}` in {msg:?}");
    }
    for w in words {
        assert!(msg.contains(w), "expected `{w}` in {msg:?}");
    }
    msg.to_string()
}

const TANKS: &str = "name: bad\ncomponents:\n  tank_a: {kind: reservoir, volume: \"40 L\"}\n";
const LINKS: &str =
    "  o: {kind: orifice, area: \"1 mm2\"}\nconnections:\n  - [tank_a.port, o.a]\n  - [o.b, tank_b.port]\n";

/// The test model with `tank_b` written as `tank_b_yaml` (starting on line 4).
fn with_tank_b(tank_b_yaml: &str) -> String {
    format!("{TANKS}{tank_b_yaml}{LINKS}")
}

#[test]
fn yaml_syntax_error() {
    let y = "name: s\ncomponents:\n  tank_a: {kind: reservoir, volume: \"40 L\"\n  tank_b: {kind: reservoir, volume: \"20 L\"}\n";
    expect_error("check", y, 4, None, &["YAML syntax error"]);
}

#[test]
fn unknown_component_kind() {
    let m = expect_error(
        "check",
        &with_tank_b("  tank_b: {kind: resevoir, volume: \"20 L\"}\n"),
        4,
        Some("components.tank_b.kind"),
        &["unknown component kind `resevoir`"],
    );
    assert!(m.contains("did you mean `reservoir`"), "{m}");
}

#[test]
fn missing_parameter() {
    expect_error(
        "check",
        &with_tank_b("  tank_b: {kind: reservoir, p0: \"20 psig\"}\n"),
        4,
        Some("components.tank_b"),
        &["missing parameter `volume`"],
    );
}

#[test]
fn mistyped_parameter_list_for_number() {
    expect_error(
        "check",
        &with_tank_b("  tank_b:\n    kind: reservoir\n    volume: [20, 30]\n"),
        6,
        Some("components.tank_b.volume"),
        &["expected a number"],
    );
}

#[test]
fn mistyped_parameter_text_for_number() {
    expect_error(
        "check",
        &with_tank_b("  tank_b:\n    kind: reservoir\n    volume: twenty\n"),
        6,
        Some("components.tank_b.volume"),
        &["twenty", "not a number"],
    );
}

#[test]
fn unit_mismatch() {
    expect_error(
        "check",
        &with_tank_b("  tank_b:\n    kind: reservoir\n    volume: \"90 psig\"\n"),
        6,
        Some("components.tank_b.volume"),
        &["pressure", "expected a volume"],
    );
}

#[test]
fn unknown_unit() {
    expect_error(
        "check",
        &with_tank_b("  tank_b:\n    kind: reservoir\n    volume: \"3 furlongs\"\n"),
        6,
        Some("components.tank_b.volume"),
        &["unknown unit `furlongs`"],
    );
}

#[test]
fn unknown_parameter_name() {
    let m = expect_error(
        "check",
        &with_tank_b("  tank_b:\n    kind: reservoir\n    volume: \"20 L\"\n    volumme: \"20 L\"\n"),
        7,
        Some("components.tank_b.volumme"),
        &["unknown parameter `volumme`"],
    );
    assert!(m.contains("did you mean `volume`"), "{m}");
}

#[test]
fn unknown_top_level_field() {
    expect_error(
        "check",
        &format!("{}sceanrios: {{}}\n", with_tank_b("  tank_b: {kind: reservoir, volume: \"20 L\"}\n")),
        9,
        Some("sceanrios"),
        &["unknown field `sceanrios`"],
    );
}

#[test]
fn dangling_port() {
    let y = format!("{TANKS}  tank_b: {{kind: reservoir, volume: \"20 L\"}}\n  o: {{kind: orifice, area: \"1 mm2\"}}\nconnections:\n  - [tank_a.port, o.a]\n");
    // o.b is left open: the first unconnected port found is named
    let m = expect_error("check", &y, 4, Some("components.tank_b"), &["not connected", "dangling"]);
    assert!(m.contains("`port` of `tank_b`"), "{m}");
}

#[test]
fn pneumatic_to_mechanical_port() {
    let y = "name: bad\ncomponents:\n  tank_a: {kind: reservoir, volume: \"40 L\"}\n  atm: {kind: atmosphere}\n  ch: {kind: chamber, initial_volume: \"7.6 cm3\", area: \"0.5 cm2\"}\n  o: {kind: orifice, area: \"1 mm2\"}\nconnections:\n  - [tank_a.port, o.a]\n  - [o.b, ch.port]\n  - [atm.port, ch.stroke]\n";
    expect_error(
        "check",
        y,
        10,
        Some("connections[2][1]"),
        &["cannot connect mechanical port `ch.stroke` to pneumatic port `atm.port`"],
    );
}

#[test]
fn port_that_does_not_exist() {
    let y = format!("{TANKS}  tank_b: {{kind: reservoir, volume: \"20 L\"}}\n  o: {{kind: orifice, area: \"1 mm2\"}}\nconnections:\n  - [tank_a.port, o.a]\n  - [o.c, tank_b.port]\n");
    expect_error("check", &y, 8, Some("connections[1][0]"), &["has no port `c`", "ports: a, b"]);
}

#[test]
fn component_that_does_not_exist() {
    let y = format!("{TANKS}  tank_b: {{kind: reservoir, volume: \"20 L\"}}\n  o: {{kind: orifice, area: \"1 mm2\"}}\nconnections:\n  - [tank_a.port, o.a]\n  - [o.b, tank_c.port]\n");
    expect_error("check", &y, 8, Some("connections[1][1]"), &["no component named `tank_c`"]);
}

#[test]
fn impossible_value_negative_volume() {
    expect_error(
        "check",
        &with_tank_b("  tank_b:\n    kind: reservoir\n    volume: \"-20 L\"\n"),
        6,
        Some("components.tank_b.volume"),
        &["`volume` must be positive"],
    );
}

#[test]
fn impossible_value_negative_area() {
    let y = format!("{TANKS}  tank_b: {{kind: reservoir, volume: \"20 L\"}}\n  o:\n    kind: orifice\n    area: \"-1 mm2\"\nconnections:\n  - [tank_a.port, o.a]\n  - [o.b, tank_b.port]\n");
    expect_error("check", &y, 7, Some("components.o.area"), &["`area` must be zero or positive"]);
}

#[test]
fn two_owners_of_one_net() {
    let y = format!(
        "{TANKS}  tank_b: {{kind: reservoir, volume: \"20 L\"}}\nconnections:\n  - [tank_a.port, tank_b.port]\n"
    );
    expect_error(
        "check",
        &y,
        4,
        Some("components.tank_b"),
        &["`tank_a.port` and `tank_b.port` both define the pressure of one net"],
    );
}

const SCENARIO_BAD_TARGET: &str = "name: bad\ncomponents:\n  tank_a: {kind: reservoir, volume: \"40 L\"}\n  tank_b: {kind: reservoir, volume: \"20 L\"}\n  o: {kind: orifice, area: \"1 mm2\"}\nconnections:\n  - [tank_a.port, o.a]\n  - [o.b, tank_b.port]\nscenarios:\n  default:\n    duration: \"2 s\"\n    events:\n      - at: \"1 s\"\n        set: {o.shut: 0}\n";

#[test]
fn scenario_event_targets_missing_state_on_run() {
    let m = expect_error(
        "run",
        SCENARIO_BAD_TARGET,
        14,
        Some("scenarios.default.events[0].set.o.shut"),
        &["`o.shut` is not a settable state", "o.open"],
    );
    assert!(m.contains("did you mean `o.open`") || m.contains("settable: o.open"), "{m}");
}

#[test]
fn scenario_event_targets_missing_state_on_check() {
    // `check` validates the scenarios too, without running
    expect_error(
        "check",
        SCENARIO_BAD_TARGET,
        14,
        Some("scenarios.default.events[0].set.o.shut"),
        &["`o.shut` is not a settable state"],
    );
}

#[test]
fn scenario_until_names_missing_output() {
    let y = SCENARIO_BAD_TARGET
        .replace("    events:\n      - at: \"1 s\"\n        set: {o.shut: 0}\n", "    until: \"tank_c.p > 2 psig\"\n");
    expect_error("check", &y, 12, Some("scenarios.default.until"), &["`tank_c.p` is not an output"]);
}

#[test]
fn scenario_event_outside_run() {
    let y = SCENARIO_BAD_TARGET.replace("at: \"1 s\"", "at: \"5 s\"");
    expect_error("check", &y, 13, Some("scenarios.default.events[0].at"), &["outside the run"]);
}

#[test]
fn library_file_not_found() {
    let y = "name: bad\nlibrary: [pneumatic.yaml, no_such_library.yaml]\ncomponents:\n  tank_a: {kind: reservoir, volume: \"40 L\"}\n";
    expect_error("check", y, 2, Some("library[1]"), &["library file `no_such_library.yaml` not found"]);
}

/// Check `m.yaml` (using `mylib.yaml`) and expect one error line in the library file at `line`,
/// naming `field` and containing `words`.
fn expect_library_error(lib_yaml: &str, model_yaml: &str, line: usize, field: &str, words: &[&str]) {
    let dir = tempfile::tempdir().unwrap();
    let lib = dir.path().join("mylib.yaml");
    std::fs::write(&lib, lib_yaml).unwrap();
    let model = dir.path().join("m.yaml");
    std::fs::write(&model, model_yaml).unwrap();
    let out = consist(&["check", model.to_str().unwrap()], dir.path());
    let msg = String::from_utf8_lossy(&out.stderr).trim_end().to_string();
    assert!(out.status.code().is_some_and(|c| c != 0 && c != 101), "{msg}");
    assert_eq!(msg.lines().count(), 1, "{msg}");
    assert!(msg.starts_with(&format!("error: {}:{line}:", lib.display())), "{msg}");
    assert!(msg.contains(&format!("field `{field}`")), "{msg}");
    for w in words {
        assert!(msg.contains(w), "expected `{w}` in {msg:?}");
    }
}

/// An error inside a library file names the library file and its line.
#[test]
fn error_inside_a_library_file_names_that_file() {
    expect_library_error(
        "doc: test\nparts:\n  big_tank:\n    kind: reservoir\n    parameters:\n      volume: {value: \"40 parsecs3\", source: \"none\"}\n",
        "name: m\nlibrary: [mylib.yaml]\ncomponents:\n  t: {kind: big_tank}\n",
        6,
        "parts.big_tank.parameters.volume",
        &["unknown unit"],
    );
}

/// A number written inside a library composite would carry no source: it is refused, and the
/// message says how to declare it.
#[test]
fn literal_inside_a_library_composite_is_refused() {
    expect_library_error(
        "doc: test\nparts:\n  pair:\n    components:\n      a: {kind: reservoir, volume: \"40 L\"}\n    ports:\n      port: a.port\n",
        "name: m\nlibrary: [mylib.yaml]\ncomponents:\n  p: {kind: pair}\n  cap: {kind: plug}\nconnections:\n  - [p.port, cap.port]\n",
        5,
        "parts.pair.components.a.volume",
        &["needs a source", "$name"],
    );
}

#[test]
fn model_file_not_found() {
    let dir = tempfile::tempdir().unwrap();
    let out = consist(&["check", "nowhere.yaml"], dir.path());
    let msg = String::from_utf8_lossy(&out.stderr).trim_end().to_string();
    assert!(out.status.code().is_some_and(|c| c != 0 && c != 101), "{msg}");
    assert_eq!(msg.lines().count(), 1, "{msg}");
    assert!(msg.contains("nowhere.yaml"), "{msg}");
}

#[test]
fn unknown_scenario_name() {
    let dir = tempfile::tempdir().unwrap();
    let model = common::repo("models/two_reservoirs.yaml");
    let out = consist(
        &["run", model.to_str().unwrap(), "--scenario", "nope", "--out", dir.path().to_str().unwrap()],
        dir.path(),
    );
    let msg = String::from_utf8_lossy(&out.stderr).trim_end().to_string();
    assert!(out.status.code().is_some_and(|c| c != 0 && c != 101), "{msg}");
    assert_eq!(msg.lines().count(), 1, "{msg}");
    assert!(msg.contains("no scenario `nope`") && msg.contains("default"), "{msg}");
}

/// A stroke net that no piston closes is structurally singular: named, with its line.
#[test]
fn structurally_singular_mechanical_net() {
    let y = "name: s\ncomponents:\n  tank_a: {kind: reservoir, volume: \"40 L\"}\n  ch: {kind: chamber, initial_volume: \"7.6 cm3\", area: \"0.5 cm2\"}\n  passage: {kind: valve_passage, diameter: \"0.5 cm\", max_stroke: \"0.15 cm\"}\nconnections:\n  - [tank_a.port, passage.a]\n  - [passage.b, ch.port]\n  - [ch.stroke, passage.stroke]\n";
    expect_error("check", y, 4, Some("components.ch"), &["structurally singular", "`ch.stroke`"]);
}

/// A solver failure names the time and what misbehaved: a junction between two closed orifices
/// has a flow balance that does not depend on its pressure (numerically singular).
#[test]
fn solver_failure_names_time_and_unknown() {
    let yaml = r#"name: closes
components:
  tank: {kind: reservoir, volume: "40 L", p0: "90 psig"}
  first: {kind: orifice, area: "1 mm2", open: 0}
  second: {kind: orifice, area: "1 mm2", open: 0}
  air: {kind: atmosphere}
connections:
  - [tank.port, first.a]
  - [first.b, second.a]
  - [second.b, air.port]
scenarios:
  default:
    duration: "2 s"
"#;
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("closes.yaml");
    std::fs::write(&file, yaml).unwrap();
    let out = consist(&["run", file.to_str().unwrap(), "--out", dir.path().join("o").to_str().unwrap()], dir.path());
    let stderr = String::from_utf8_lossy(&out.stderr).into_owned();
    assert!(out.status.code().is_some_and(|c| c != 0 && c != 101), "exit {:?}: {stderr}", out.status.code());
    let msg = stderr.trim_end();
    assert_eq!(msg.lines().count(), 1, "{msg:?}");
    assert!(msg.contains("solver failed at t = 0.0"), "expected the failure time in {msg:?}");
    assert!(msg.contains("singular"), "expected the cause in {msg:?}");
    assert!(msg.contains("first.b"), "expected the junction `first.b` named in {msg:?}");
}

#[test]
fn scenario_record_pattern_matching_nothing() {
    let y = SCENARIO_BAD_TARGET.replace(
        "    events:\n      - at: \"1 s\"\n        set: {o.shut: 0}\n",
        "    record: [\"tank_*.p\", \"tank_c.*\"]\n",
    );
    expect_error("check", &y, 12, Some("scenarios.default.record[1]"), &["`tank_c.*` matches no output"]);
}

#[test]
fn override_index_beyond_the_count() {
    let y = "name: bad\ncomponents:\n  tank:\n    kind: reservoir\n    volume: \"1 L\"\n    count: 3\n    overrides:\n      \"5\": {volume: \"2 L\"}\n  o: {kind: orifice, area: \"1 mm2\", count: 3}\n  air: {kind: atmosphere}\nconnections:\n  - for: i in 0..3\n    connect: [\"tank[{i}].port\", \"o[{i}].a\"]\n  - for: i in 0..3\n    connect: [\"o[{i}].b\", air.port]\n";
    expect_error("check", y, 8, Some("components.tank.overrides.5"), &["not an index or a range", "below the count 3"]);
}
