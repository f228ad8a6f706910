//! `gyrodyn eval`: torques at states read from CSV.
//!
//! The whole input is read and checked before anything is written, so a bad
//! row never leaves half a table on stdout.

use crate::Failure;
use crate::params::UnitSlip;
use gyrodyn_deriver::Output;
use gyrodyn_deriver::diag::suggest;
use gyrodyn_deriver::eval::State;
use std::path::Path;

/// Applies `--set name=value` overrides (SI) to parameter values, printing its warnings and notes.
pub fn apply_overrides_to(
    out: &Output,
    values: Vec<f64>,
    groups: &[(String, f64)],
    set: &[String],
) -> Result<Vec<f64>, Failure> {
    let (values, notes) = overrides(out, values, groups, set, "--set")?;
    for n in notes {
        eprintln!("{n}");
    }
    Ok(values)
}

/// The number `v` of the override `arg` given by `flag`: an error naming both when it is not a
/// finite number.
pub fn override_number(flag: &str, arg: &str, v: &str) -> Result<f64, Failure> {
    let x: f64 = v
        .trim()
        .parse()
        .map_err(|_| Failure::input(format!("error: {flag} `{arg}`: `{}` is not a number", v.trim())))?;
    if !x.is_finite() {
        return Err(Failure::input(format!("error: {flag} `{arg}`: the value must be finite")));
    }
    if gyrodyn_replay::series::underflows_to_zero(v, x) {
        return Err(Failure::input(format!(
            "error: {flag} `{arg}`: `{}` is below the smallest 64-bit float and would be read as 0; write 0 if you mean it",
            v.trim()
        )));
    }
    Ok(x)
}

/// The message for a name that is not a parameter of the spec: "the spec has no parameter `x`",
/// with a hint (a group, a coordinate, or the nearest parameter's name).
pub fn no_parameter(out: &Output, name: &str) -> String {
    let m = &out.derivation.model;
    let hint = if out.equations.groups.iter().any(|g| g.name == name) {
        format!(" (`{name}` is a group: set it under `groups:` in a --params file)")
    } else if let Some(c) = m
        .coords
        .iter()
        .find(|c| [c.name.clone(), format!("{}_dot", c.name), format!("{}_ddot", c.name)].iter().any(|n| n == name))
    {
        let what = if c.name == name { "a coordinate".to_string() } else { format!("coordinate `{}`'s rate", c.name) };
        format!(" (`{name}` is {what}: its values come from the input CSV)")
    } else {
        suggest(name, m.params.iter().map(|p| p.name.as_str()))
            .map_or(String::new(), |x| format!(" (did you mean `{x}`?)"))
    };
    format!("the spec has no parameter `{name}`{hint}")
}

/// Applies `name=value` overrides (SI) given by the command-line flag `flag` to parameter values:
/// the values, and the warnings (a likely unit slip) and notes (an override that changes nothing)
/// for stderr. An unknown name, a value that is not a finite number, or values that no longer
/// describe a physical system are errors that name the flag and the override.
pub fn overrides(
    out: &Output,
    mut values: Vec<f64>,
    groups: &[(String, f64)],
    set: &[String],
    flag: &str,
) -> Result<(Vec<f64>, Vec<String>), Failure> {
    let mut notes = Vec::new();
    let m = &out.derivation.model;
    let mut set_index: Vec<(usize, &str)> = Vec::new();
    for s in set {
        let Some((name, value)) = s.split_once('=') else {
            return Err(Failure::input(format!("error: {flag} `{s}`: expected NAME=VALUE, e.g. {flag} z_H=0.1")));
        };
        let name = name.trim();
        let Some(i) = m.param_index(name) else {
            return Err(Failure::input(format!("error: {flag} `{s}`: {}", no_parameter(out, name))));
        };
        if let Some((_, first)) = set_index.iter().find(|(j, _)| *j == i) {
            return Err(Failure::input(format!(
                "error: {flag} `{s}`: `{name}` is already set by {flag} `{first}`; give each parameter once"
            )));
        }
        let v = override_number(flag, s, value)?;
        match crate::params::unit_slip(v, m, i) {
            Some(UnitSlip::FullTurn) => notes.push(format!(
                "warning: {flag} `{s}`: {} rad is more than a full turn: {flag} angles are in rad",
                crate::numbers::plain(v)
            )),
            Some(UnitSlip::Ratio(ratio)) => notes.push(format!(
                "warning: {flag} `{s}` is {} the spec's {:e}: {flag} values are SI (m, kg, rad), not the spec's units",
                crate::params::times(ratio),
                m.params[i].value
            )),
            None => {}
        }
        values[i] = v;
        set_index.push((i, s.as_str()));
    }
    // The overridden values must still describe a physical system.
    if let Some(v) =
        m.check_values(&values).into_iter().find(|v| v.params.iter().any(|p| set_index.iter().any(|(i, _)| i == p)))
    {
        let culprit = set_index.iter().rev().find(|(i, _)| v.params.contains(i)).map_or("", |(_, s)| *s);
        // The unit-slip warnings go with the error: they are its likely cause (`I_Hxy=600000`,
        // g mm^2 typed as SI, had been refused without them).
        let warnings: String = notes.iter().map(|n| format!("{n}\n")).collect();
        return Err(Failure::input(format!("{warnings}error: {flag} `{culprit}`: {v}")));
    }
    // A parameter can be used by the spec and still cancel from the torques (the head COM's x
    // for a head that only rolls about x), or enter only columns a params file sets: say so, or
    // the unchanged output looks like a bug.
    if set_index.is_empty() {
        return Ok((values, notes));
    }
    let in_tau = crate::params::params_the_torques_use(out, &[]);
    let with_groups = (!groups.is_empty()).then(|| crate::params::params_the_torques_use(out, groups));
    let used = with_groups.as_ref().unwrap_or(&in_tau);
    for (i, s) in &set_index {
        if !used.contains(i) {
            let name = &m.params[*i].name;
            let how = if in_tau.contains(i) {
                format!("the torques depend on `{name}` only through columns the params file sets")
            } else {
                format!("the torques do not depend on `{name}`")
            };
            notes.push(format!("note: {flag} `{s}`: {how}, so it changes nothing"));
        }
    }
    // A parameter that also enters columns the params file sets changes only the others.
    if !groups.is_empty() {
        let reg = gyrodyn_deriver::regressor::Regressor::new(m, &out.equations);
        for (i, s) in set_index.iter().filter(|(i, _)| used.contains(i)) {
            let fixed: Vec<String> = reg
                .columns
                .iter()
                .filter(|c| groups.iter().any(|(n, _)| *n == c.name))
                .filter(|c| c.theta.vars().iter().any(|v| v.is_constant() && v.index() == *i))
                .map(|c| format!("`{}`", c.name))
                .collect();
            if !fixed.is_empty() {
                notes.push(format!(
                    "note: {flag} `{s}`: the params file sets {}, which `{}` also enters; the file's value{} stay{}: {flag} changes only the columns the file does not set",
                    fixed.join(", "),
                    m.params[*i].name,
                    if fixed.len() == 1 { "" } else { "s" },
                    if fixed.len() == 1 { "s" } else { "" }
                ));
            }
        }
    }
    Ok((values, notes))
}

/// Reads states from a CSV file, evaluates every torque, returns the output
/// CSV. A params file (`--params`) is applied first, then `--set`.
pub fn eval_csv(out: &Output, input: &Path, set: &[String], params: Option<&Path>) -> Result<String, Failure> {
    let (mut resolved, _) = crate::params::resolve_optional(out, params)?;
    resolved.values = apply_overrides_to(out, resolved.values, &resolved.groups, set)?;
    let m = &out.derivation.model;
    let file = input.display().to_string();
    let text = crate::read_text(input, crate::MAX_CSV_BYTES)?;
    let names: Vec<String> = m.coords.iter().map(|c| c.name.clone()).collect();
    // A wheel may be left out of the file entirely: it spins at the spec's nominal rate (as in
    // replay), where its angle does not enter the torques.
    let defaults: Vec<Option<f64>> = (0..m.coords.len())
        .map(|i| m.coords[i].nominal_rate.filter(|_| !crate::replay::position_enters(out, i)))
        .collect();
    let (states, defaulted) = read_states(&text, &file, &names, &defaults)?;
    for i in defaulted {
        eprintln!(
            "note: {file} has no `{0}`, `{0}_dot`, `{0}_ddot` columns: `{0}` spins at the spec's nominal rate {1} rad/s (its angle does not enter the torques)",
            names[i],
            crate::numbers::fixed(defaults[i].unwrap_or(0.0), 4)
        );
    }
    // The state furthest outside the spec's limits per coordinate (degrees given as rad, the
    // wrong column): warned, as replay does.
    for (i, c) in m.coords.iter().enumerate() {
        if let Some((row, note)) = crate::numbers::outside_limits(c, states.iter().map(|(st, _)| st.q[i])) {
            eprintln!("warning: {file}:{}: row {}: {note}", states[row].1, row + 1);
        }
    }
    let ev = crate::params::Torques::new(out, &resolved);
    let mut s = String::with_capacity(states.len() * names.len() * 25 + 64);
    s += &names.iter().map(|n| format!("tau_{n}")).collect::<Vec<_>>().join(",");
    s.push('\n');
    for (row, (st, line)) in states.iter().enumerate() {
        let tau = ev.eval(st).map_err(|e| Failure { code: 1, message: format!("internal error: {e}") })?;
        if let Some(k) = tau.iter().position(|x| !x.is_finite()) {
            return Err(Failure::input(format!(
                "{file}:{line}: error: row {}: tau_{} is {} ({})",
                row + 1,
                names[k],
                tau[k],
                crate::params::non_finite_cause(out, st, params, set)
            )));
        }
        let cells: Vec<String> = tau.iter().map(|x| format!("{x:.16e}")).collect();
        s += &cells.join(",");
        s.push('\n');
    }
    Ok(s)
}

/// Parses a CSV of states for the named coordinates, each with its file line.
/// Errors name the row (1-based data row and file line) and the column; a
/// header without data rows gives no states (and `eval` a header-only CSV).
/// A coordinate with a `defaults` rate may be absent from the header altogether (all three
/// columns): it then has that rate, zero angle and acceleration; the second value lists them.
/// Or it may be given by its rate alone (`c_dot`, with `c_ddot` if the file has it, else 0),
/// its angle then 0. A cell must be a finite number a 64-bit float holds
/// ([`gyrodyn_replay::series::out_of_range`]: `1e-400`, not zero but read as 0, is an error;
/// a subnormal is read as it parses).
pub fn read_states(text: &str, file: &str, coords: &[String], defaults: &[Option<f64>]) -> Result<StatesRead, Failure> {
    if text.trim().is_empty() {
        return Err(Failure::input(format!(
            "{file}:1: error: the file is empty: expected a header row naming the columns {}",
            expected_columns(coords, defaults)
        )));
    }
    let mut rdr =
        csv::ReaderBuilder::new().has_headers(true).trim(csv::Trim::All).flexible(false).from_reader(text.as_bytes());
    let headers =
        rdr.headers().map_err(|e| Failure::input(format!("{file}:1: error: cannot read the header row: {e}")))?.clone();
    let mut col = std::collections::HashMap::new();
    for (j, h) in headers.iter().enumerate() {
        if h.is_empty() {
            return Err(Failure::input(format!("{file}:1: error: column {} has an empty name", j + 1)));
        }
        if col.insert(h.to_string(), j).is_some() {
            return Err(Failure::input(format!("{file}:1: error: column `{h}` appears twice in the header")));
        }
    }
    let absent = |c: &String| ["", "_dot", "_ddot"].iter().all(|s| !col.contains_key(format!("{c}{s}").as_str()));
    let defaulted: Vec<usize> =
        (0..coords.len()).filter(|&i| defaults.get(i).copied().flatten().is_some() && absent(&coords[i])).collect();
    let mut need = Vec::new();
    let mut slot = Vec::new();
    for (i, c) in coords.iter().enumerate() {
        if defaulted.contains(&i) {
            continue;
        }
        // A wheel whose angle does not enter the torques may be given by its rate alone, as
        // replay takes it, with its acceleration if the file has it, else 0 (eval had asked
        // for the angle and the acceleration too: helper-74).
        let by_rate = defaults.get(i).copied().flatten().is_some()
            && !col.contains_key(c.as_str())
            && col.contains_key(format!("{c}_dot").as_str());
        for (k, suffix) in ["", "_dot", "_ddot"].iter().enumerate() {
            let name = format!("{c}{suffix}");
            if by_rate && (k == 0 || (k == 2 && !col.contains_key(name.as_str()))) {
                continue;
            }
            need.push(name);
            slot.push((i, k));
        }
    }
    let missing: Vec<&String> = need.iter().filter(|n| !col.contains_key(n.as_str())).collect();
    if !missing.is_empty() {
        let fields: Vec<&str> = headers.iter().collect();
        let hint = crate::table::typo_hint(&missing, &fields, &need);
        let list: Vec<String> = missing.iter().map(|m| format!("`{m}`")).collect();
        return Err(Failure::input(format!(
            "{file}:1: error: missing column{} {}{hint}; the header must name {}{}",
            if missing.len() == 1 { "" } else { "s" },
            list.join(", "),
            expected_columns(coords, defaults),
            gyrodyn_replay::csv_hints::separator_hint(&fields)
        )));
    }
    let idx: Vec<usize> = need.iter().map(|n| col[n.as_str()]).collect();
    let n = coords.len();
    let mut states = Vec::new();
    let mut lines = gyrodyn_replay::csv_hints::LineCounter::new(text.as_bytes());
    for (r, rec) in rdr.records().enumerate() {
        let row = r + 1;
        let rec = rec.map_err(|e| crate::table::record_failure(text, file, &e, row))?;
        let line = crate::table::record_line(&mut lines, rec.position(), row);
        let mut st = State { q: vec![0.0; n], qd: vec![0.0; n], qdd: vec![0.0; n] };
        for &i in &defaulted {
            st.qd[i] = defaults[i].unwrap_or(0.0);
        }
        for (k, &j) in idx.iter().enumerate() {
            let cell = rec.get(j).unwrap_or("");
            let v: f64 = cell.parse().map_err(|_| {
                Failure::input(format!(
                    "{file}:{line}: error: row {row}, column `{}`: `{cell}` is not a number",
                    need[k]
                ))
            })?;
            // A literal beyond a double (`1e-400` had been read as 0 without a word).
            if let Some(why) = gyrodyn_replay::series::out_of_range(cell, v) {
                return Err(Failure::input(format!("{file}:{line}: error: row {row}, column `{}`: {why}", need[k])));
            }
            if !v.is_finite() {
                return Err(Failure::input(format!(
                    "{file}:{line}: error: row {row}, column `{}`: `{cell}` is not finite",
                    need[k]
                )));
            }
            let (i, which) = slot[k];
            match which {
                0 => st.q[i] = v,
                1 => st.qd[i] = v,
                _ => st.qdd[i] = v,
            }
        }
        states.push((st, line));
    }
    Ok((states, defaulted))
}

fn expected_columns(coords: &[String], defaults: &[Option<f64>]) -> String {
    coords
        .iter()
        .enumerate()
        .map(|(i, c)| {
            let cols = format!("`{c}`, `{c}_dot`, `{c}_ddot`");
            if defaults.get(i).copied().flatten().is_some() {
                format!("{cols} (or `{c}_dot` alone, or none of them: the nominal speed)")
            } else {
                cols
            }
        })
        .collect::<Vec<_>>()
        .join("; ")
}

/// The states read from a file, each with its line, and the coordinates left at their defaults.
pub type StatesRead = (Vec<(State, u64)>, Vec<usize>);
