//! The Python oracles (tests/oracle/): the interpreter, one run of a script with a JSON
//! request, the same behind a visible skip, and JSON arrays as numbers.

use serde_json::Value;

/// The Python interpreter of the test oracles: `$LIEPLAN_PYTHON`, else the venv that
/// scripts/test.sh builds (`target/venv/bin/python`). Never a bare `python3`, which may lack
/// the pinned packages of tests/oracle/requirements.txt. `Err` says what is missing.
pub fn python() -> Result<std::path::PathBuf, String> {
    if let Some(p) = std::env::var_os("LIEPLAN_PYTHON") {
        let p = std::path::PathBuf::from(p);
        return if p.is_file() {
            Ok(p)
        } else {
            Err(format!("LIEPLAN_PYTHON={} is not a file", p.display()))
        };
    }
    let venv = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("target/venv/bin/python");
    if venv.is_file() {
        Ok(venv)
    } else {
        Err(format!(
            "no Python oracle: LIEPLAN_PYTHON is unset and {} does not exist",
            venv.display()
        ))
    }
}

/// Runs the Python oracle `script` (a path under tests/oracle/) with `python`, the JSON
/// `request` on its stdin, and returns its JSON answer; fails the test with the script's
/// stderr (and the fix) when it does not succeed. Every oracle test speaks to Python this way.
pub fn run_oracle(
    python: &std::path::Path,
    script: &str,
    request: &serde_json::Value,
) -> serde_json::Value {
    use std::io::Write as _;
    use std::process::{Command, Stdio};
    let script = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join(script);
    let mut child = Command::new(python)
        .arg(&script)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap_or_else(|e| panic!("{} does not run: {e}", python.display()));
    child
        .stdin
        .take()
        .expect("the oracle's stdin")
        .write_all(request.to_string().as_bytes())
        .expect("the request written");
    let out = child.wait_with_output().expect("the oracle finishes");
    assert!(
        out.status.success(),
        "{} failed (scripts/test.sh builds the venv with tests/oracle/requirements.txt): {}",
        script.display(),
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).expect("the oracle answers JSON")
}

/// The answer of the oracle `script` to `request`, or `None` when no interpreter is found and
/// the test is skipped visibly (`var=1`, see `skip`; `what` names the oracle in the message).
pub fn oracle(what: &str, var: &str, script: &str, request: &Value) -> Option<Value> {
    let python = match python() {
        Ok(p) => p,
        Err(why) => {
            super::skip(what, var, &why);
            return None;
        }
    };
    Some(run_oracle(&python, script, request))
}

/// A JSON array of numbers as floats.
pub fn floats(v: &Value) -> Vec<f64> {
    v.as_array()
        .expect("an array")
        .iter()
        .map(|x| x.as_f64().expect("a number"))
        .collect()
}
