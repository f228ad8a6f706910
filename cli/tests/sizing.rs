//! The worked sizing example of docs/sizing.md, recomputed: a sweep of the cage spring of
//! specs/passive_gimbal.yaml under a prescribed head roll, with `replay --free alpha --stops`,
//! and the damper and spring the linear theory calls optimal. The table in the docs must equal
//! the one computed here (it is printed on a difference), and the physics it shows is asserted:
//! a softer spring swings the cage further and resists more, until the stops take over; where
//! the cage's swing is small the resistance is the linear theory's (computed here from the
//! spec's values, not from gyrodyn's equations); the optimal damper resists more than four
//! times as much as the spec's, within the stops.

mod common;
use common::*;
use gyrodyn_deriver::{Limits, derive_file};

/// The exercise: 0.3 rad (17°) lateral flexion at 0.5 Hz, 4 s at 500 Hz; the analysed window
/// is the second period (the free gimbal starts from rest).
const AMPLITUDE: f64 = 0.3;
const SAMPLES: usize = 2001;
const WINDOW_START_S: f64 = 2.0;

/// The page's command for the exercise's motion file.
const SINE: &str = "gyrodyn sine --sine phi=0.3,0.5 --duration 4 --rate 500";

/// The springs swept (N m/rad) at the spec's damper; the spec's spring is 0.03.
const SPRINGS: [f64; 7] = [0.0, 0.01, 0.02, 0.03, 0.05, 0.1, 0.3];

/// The lines of `docs` between `<!-- NAME: begin -->` and `<!-- NAME: end -->`.
fn between_markers<'a>(docs: &'a str, name: &str) -> &'a str {
    let (begin, end) = (format!("<!-- {name}: begin -->\n"), format!("<!-- {name}: end -->"));
    let start = docs.find(&begin).unwrap_or_else(|| panic!("the {name}'s begin marker")) + begin.len();
    let stop = docs.find(&end).unwrap_or_else(|| panic!("the {name}'s end marker"));
    &docs[start..stop]
}

/// What one design does over the analysed period, from `gyrodyn size`'s CSV row.
struct Outcome {
    peak: f64,
    contacts: usize,
    contact_speed: f64,
    load: f64,
    rms: f64,
    damping: f64,
    inertia: f64,
}

/// The sizing command of the docs page for `designs` (the spring sweep at the spec's damper,
/// then the other designs), as its argument list.
fn command(motion: &str, designs: &[(f64, f64)]) -> Vec<String> {
    let mut args: Vec<String> = ["size", "specs/passive_gimbal.yaml", "--motion", motion, "--derivatives", "none"]
        .iter()
        .map(|a| a.to_string())
        .collect();
    args.extend(["--free", "alpha", "--stops", "--from", &WINDOW_START_S.to_string()].map(String::from));
    let springs: Vec<String> = SPRINGS.iter().map(f64::to_string).collect();
    args.extend(["--sweep".to_string(), format!("k_alpha={}", springs.join(","))]);
    for (k, b) in &designs[SPRINGS.len()..] {
        args.extend(["--design".to_string(), format!("k_alpha={k},b_alpha={b}")]);
    }
    args
}

/// Runs the command and reads a row per design.
fn outcomes(dir: &std::path::Path, designs: &[(f64, f64)]) -> Vec<Outcome> {
    let m = s(&dir.join("head.csv"));
    let args = command(&m, designs);
    let o = gyrodyn(&args.iter().map(String::as_str).collect::<Vec<_>>());
    assert!(o.status.success(), "{}", stderr(&o));
    let csv = Csv::parse(&stdout(&o));
    assert_eq!(csv.rows.len(), designs.len());
    let cell = |r: usize, c: &str| csv.rows[r][csv.index(c)];
    (0..designs.len())
        .map(|r| {
            assert_eq!((cell(r, "k_alpha"), cell(r, "b_alpha")), designs[r], "row {r}'s design");
            let contacts = cell(r, "contacts_alpha") as usize;
            Outcome {
                peak: cell(r, "peak_alpha"),
                contacts,
                contact_speed: if contacts > 0 { cell(r, "fastest_contact_alpha") } else { f64::NAN },
                load: if contacts > 0 { cell(r, "largest_stop_load_alpha") } else { f64::NAN },
                rms: cell(r, "gyro_rms_phi"),
                damping: cell(r, "damping_phi"),
                inertia: cell(r, "inertia_phi"),
            }
        })
        .collect()
}

#[test]
fn the_sizing_example_of_the_docs_is_reproduced() {
    let dir = tmpdir("sizing", "sweep");
    // The exercise as the page makes it, `gyrodyn sine`, equal to the test's own head roll.
    let o = gyrodyn(&SINE.split(' ').skip(1).collect::<Vec<_>>());
    assert!(o.status.success(), "{}", stderr(&o));
    let (made, own) = (Csv::parse(&stdout(&o)), Csv::parse(&head_roll_text(AMPLITUDE, SAMPLES, false)));
    assert_eq!((&made.head, made.rows.len()), (&own.head, own.rows.len()));
    for (a, b) in made.rows.iter().zip(&own.rows) {
        assert!(a.iter().zip(b).all(|(x, y)| (x - y).abs() <= 1e-13), "{a:?} against {b:?}");
    }
    std::fs::write(dir.join("head.csv"), stdout(&o)).unwrap();
    let limit = 30f64.to_radians();
    let out = derive_file(&root().join("specs/passive_gimbal.yaml"), &Limits::default()).unwrap();
    let m = &out.derivation.model;
    let v = |n: &str| m.params[m.param_index(n).unwrap()].value;
    let (h, a5, b_spec, w) =
        (v("I_Wzz") * m.coords[2].nominal_rate.unwrap(), v("I_Gyy") + v("I_Wxx"), v("b_alpha"), std::f64::consts::PI);
    // The linear cage a5 alpha'' + b alpha' + k alpha = H phi' answers phi' = e^{iwt} with
    // alpha' = iw H / (k - a5 w^2 + i b w); the head feels H alpha': its part in phase with phi'
    // is a damping c, the part in phase with phi'' an inertia J.
    let den = |k: f64, b: f64| (k - a5 * w * w).powi(2) + (b * w).powi(2);
    let linear = |k: f64, b: f64| (w * w * h * h * b / den(k, b), h * h * (k - a5 * w * w) / den(k, b));
    // The most damping within the stops: c = w^2 H^2 b / D <= w H^2 / sqrt(D) (as w b <= sqrt(D))
    // and the swing H w phi_max / sqrt(D) <= limit bound it by H limit / phi_max, reached with
    // k = a5 w^2 (the spring only cancels the cage's inertia) and b = H phi_max / limit.
    let (k_opt, b_opt) = (a5 * w * w, h * AMPLITUDE / limit);
    // (Rounded to three digits, as a designer would order them.)
    let round3 = |x: f64| {
        let e = 10f64.powi(2 - x.log10().floor() as i32);
        (x * e).round() / e
    };
    let (k_opt, b_opt) = (round3(k_opt), round3(b_opt));
    let mut designs: Vec<(f64, f64)> = SPRINGS.iter().map(|&k| (k, b_spec)).collect();
    designs.push((k_opt, b_opt));
    // A design that uses its stops: no spring, a lighter damper.
    designs.push((0.0, 0.006));
    let mut table = String::from(
        "| k_alpha (N m/rad) | b_alpha (N m s/rad) | peak alpha | stop contacts | fastest contact (rad/s) | largest stop load (N m) | gyroscopic torque on the head, rms (N m) | damping c (N m s/rad): replay / linear theory | apparent inertia J (kg m^2): replay / linear theory |\n|---|---|---|---|---|---|---|---|---|\n",
    );
    let outcomes = outcomes(&dir, &designs);
    for (&(k, b), o) in designs.iter().zip(&outcomes) {
        let (c, j) = linear(k, b);
        table += &format!(
            "| {k} | {b} | {:.1}° | {} | {} | {} | {:.4} | {:.2e} / {c:.2e} | {:.2e} / {j:.2e} |\n",
            o.peak.to_degrees(),
            o.contacts,
            if o.contacts == 0 { "—".to_string() } else { format!("{:.2}", o.contact_speed) },
            if o.contacts == 0 { "—".to_string() } else { format!("{:.4}", o.load) },
            o.rms,
            o.damping,
            o.inertia,
        );
        // Small swings, no stops: the linear theory holds (cos(alpha) >= 0.95 at 18°).
        if o.contacts == 0 && o.peak < 18f64.to_radians() {
            assert!((o.damping / c - 1.0).abs() < 0.15, "k_alpha {k}: c {} against {c}", o.damping);
            assert!((o.inertia / j - 1.0).abs() < 0.15, "k_alpha {k}: J {} against {j}", o.inertia);
        }
    }
    // The physics the table shows: from the spec's spring on, stiffer springs hold the cage
    // nearer upright and resist less; the softest ones reach the stops.
    let n = SPRINGS.len();
    for i in 3..n - 1 {
        let (a, b) = (&outcomes[i], &outcomes[i + 1]);
        assert!(b.peak < a.peak && b.damping < a.damping, "{table}");
    }
    assert!(outcomes[0].peak >= limit - 1e-12 && outcomes[3].peak < limit, "{table}");
    assert!(outcomes.iter().all(|o| o.damping > 0.0), "the gyroscope resists (dissipates): {table}");
    // The optimal damper: within the stops, more than four times the spec's damping and almost
    // no apparent inertia, within 15 % of the bound H limit / phi_max (the cage's cos(alpha) at
    // its swing costs a little).
    let (opt, spec, stopped) = (&outcomes[n], &outcomes[3], &outcomes[n + 1]);
    let c_max = h * limit / AMPLITUDE;
    assert!(opt.contacts == 0 && opt.damping > 4.0 * spec.damping, "{table}");
    assert!(opt.inertia.abs() < 0.1 * spec.inertia, "{table}");
    assert!((opt.damping / c_max - 1.0).abs() < 0.15, "{} against the bound {c_max}: {table}", opt.damping);
    // The bound is for designs that stay off their stops: one that uses them passes it, at the
    // price of impacts.
    assert!(stopped.contacts > 0 && stopped.damping > c_max, "{table}");
    // Stops that bounce (the page's note): for the first design, more contacts with more
    // restitution, and the same resistance within 1 %.
    let m = s(&dir.join("head.csv"));
    let args = command(&m, &designs[..SPRINGS.len()]);
    let mut contacts = vec![outcomes[0].contacts];
    for e in ["0.3", "0.6", "0.9"] {
        let with_e: Vec<&str> = args.iter().map(String::as_str).chain(["--restitution", e]).collect();
        let o = gyrodyn(&with_e);
        assert!(o.status.success(), "{}", stderr(&o));
        let csv = Csv::parse(&stdout(&o));
        let c = csv.rows[0][csv.index("damping_phi")];
        assert!((c / outcomes[0].damping - 1.0).abs() < 0.01, "e {e}: c {c} against {}", outcomes[0].damping);
        contacts.push(csv.rows[0][csv.index("contacts_alpha")] as usize);
    }
    assert_eq!(contacts, [2, 8, 20, 94], "the page's contact counts");
    let docs = std::fs::read_to_string(root().join("docs/sizing.md")).unwrap();
    assert_eq!(
        between_markers(&docs, "sizing table"),
        table,
        "docs/sizing.md's table is out of date; replace the lines between its markers with\n{table}"
    );
    // The page shows the command that computes it (its lines continued with `\`).
    let shown = docs.replace("\\\n", " ").split_whitespace().collect::<Vec<_>>().join(" ");
    let run = format!("gyrodyn {}", command("head.csv", &designs).join(" "));
    assert!(shown.contains(&run), "docs/sizing.md does not show the command of its table:\n{run}");
    assert!(shown.contains(&format!("{SINE} > head.csv")), "docs/sizing.md does not show:\n{SINE} > head.csv");
}

/// The feedback gains of the page's actively controlled gimbal: the cage's rate servoed to `c`
/// times the head's, `alpha=-0.05*(alpha_dot - c*phi_dot) - 0.02*alpha`, spring and damper off.
const SERVO_GAINS: &str = "c=0.5,1,1.5,2";

/// The page's law, in its gain `c`.
const SERVO_LAW: &str = "alpha=-0.05*(alpha_dot - c*phi_dot) - 0.02*alpha";

/// The actively controlled gimbal of docs/sizing.md: its table is the page's command's output
/// (`--gain c=1 --sweep c=...`, one row per gain), a gain is the law with its value written in
/// (the last row, against `c` as a number), and the physics it shows holds: off the stops the
/// motor takes the power the head's motion loses to the gyroscope (energy is conserved: the
/// coupling does no work; on them the stops absorb up to 2 % more), and off the stops the head's
/// damping is the wheel's momentum times the cage's rate per head rate, `H (c + H / 0.05)` (the
/// law's rate gain 0.05 lets the gyroscopic torque itself speed the cage by `H / 0.05`), within
/// 10 %.
#[test]
fn the_active_gimbal_example_of_the_docs_is_reproduced() {
    let dir = tmpdir("sizing", "servo");
    let motion = dir.join("head.csv");
    std::fs::write(&motion, head_roll_text(AMPLITUDE, SAMPLES, false)).unwrap();
    let params = dir.join("off.yaml");
    std::fs::write(&params, "parameters: {k_alpha: 0, b_alpha: 0}\n").unwrap();
    let out = derive_file(&root().join("specs/passive_gimbal.yaml"), &Limits::default()).unwrap();
    let m = &out.derivation.model;
    let h = m.params[m.param_index("I_Wzz").unwrap()].value * m.coords[2].nominal_rate.unwrap();
    let (mo, pa) = (s(&motion), s(&params));
    let base = ["size", "specs/passive_gimbal.yaml", "--motion", &mo, "--derivatives", "none", "--free", "alpha"];
    let rest = ["--stops", "--from", "2", "--params", &pa];
    let sweep = ["--gain", "c=1", "--control", SERVO_LAW, "--sweep", SERVO_GAINS];
    let md = gyrodyn(&[&base[..], &rest, &sweep, &["--format", "markdown"]].concat());
    assert!(md.status.success(), "{}", stderr(&md));
    let table = stdout(&md);
    let o = gyrodyn(&[&base[..], &rest, &sweep].concat());
    assert!(o.status.success(), "{}", stderr(&o));
    let csv = Csv::parse(&stdout(&o));
    for (r, row) in csv.rows.iter().enumerate() {
        let cell = |n: &str| row[csv.index(n)];
        let c = cell("c");
        let (given, taken) = (cell("control_power_alpha"), cell("power_phi"));
        // Off the stops every joule the head loses reaches the motor; an inelastic stop absorbs
        // a little more (the cage's speed at each contact).
        let lost_at_stops = given + taken;
        if cell("contacts_alpha") > 0.0 {
            assert!(lost_at_stops > 0.0 && lost_at_stops < 0.02 * taken, "{c}: {given} against {taken}");
        } else {
            assert!(given < 0.0 && lost_at_stops.abs() < 1e-3 * taken.abs(), "{c}: {given} against {taken}");
            let want = h * (c + h / 0.05);
            assert!((cell("damping_phi") / want - 1.0).abs() < 0.1, "{c}: {} against {want}", cell("damping_phi"));
        }
        if r + 1 == csv.rows.len() {
            let law = SERVO_LAW.replace("c*", &format!("{c}*"));
            let one = Csv::parse(&stdout(&gyrodyn(&[&base[..], &rest, &["--control", &law]].concat())));
            for (k, name) in one.head.iter().enumerate() {
                let (x, y) = (one.rows[0][k], cell(name));
                assert!(
                    x == y || (x - y).abs() <= 1e-12 * x.abs() || (x.is_nan() && y.is_nan()),
                    "{name}: {x} against {y}"
                );
            }
        }
    }
    let docs = std::fs::read_to_string(root().join("docs/sizing.md")).unwrap();
    assert_eq!(
        between_markers(&docs, "servo table"),
        table,
        "docs/sizing.md's servo table is out of date; replace the lines between its markers with\n{table}"
    );
    let shown = docs.replace("\\\n", " ").split_whitespace().collect::<Vec<_>>().join(" ");
    let command = format!("--gain c=1 --control \"{SERVO_LAW}\" --sweep {SERVO_GAINS}");
    assert!(shown.contains(&command), "the page's command: {command}");
}

/// The Markdown `gyrodyn size specs/head3_gyro.yaml ... --coupling` prints for the page's
/// pitch-and-roll exercise (`sine` arguments), the cage `--free` (with stops) or not, and the
/// same run's CSV.
fn head3_coupling(dir: &std::path::Path, sine: &[&str], free: bool) -> (String, Csv) {
    let o = gyrodyn(&[&["sine"], sine, &["--duration", "12"]].concat());
    assert!(o.status.success(), "{}", stderr(&o));
    let motion = dir.join(format!("head3-{free}.csv"));
    std::fs::write(&motion, stdout(&o)).unwrap();
    let m = s(&motion);
    let mut args = vec!["size", "specs/head3_gyro.yaml", "--motion", &m, "--derivatives", "none"];
    if free {
        args.extend(["--free", "alpha", "--stops"]);
    }
    args.extend(["--from", "2", "--coupling"]);
    let md = gyrodyn(&[&args[..], &["--format", "markdown"]].concat());
    assert!(md.status.success(), "{}", stderr(&md));
    let csv = gyrodyn(&args);
    (stdout(&md), Csv::parse(&stdout(&csv)))
}

/// The three-axis example of docs/sizing.md: its two `--coupling` outputs are the page's
/// commands' (printed on a difference), and what the page reads from them holds: with the cage
/// locked the damping matrix is the textbook's `omega x H` (`C_phi,theta = H = -C_theta,phi` to
/// within the swings' cosines, nothing on the diagonal, no work done); with the cage free the
/// roll is damped, and the pitch's torque, nearly all unexplained by its own rate, is explained
/// by the coupling.
#[test]
fn the_three_axis_coupling_example_of_the_docs_is_reproduced() {
    let dir = tmpdir("sizing", "coupling");
    let docs = std::fs::read_to_string(root().join("docs/sizing.md")).unwrap();
    let exercise = ["--sine", "phi=0.3,0.5", "--sine", "theta=0.2,0.7", "--sine", "psi=0,0.5"];
    let (locked_md, locked) = head3_coupling(&dir, &[&exercise[..], &["--sine", "alpha=0,0.5"]].concat(), false);
    let (free_md, free) = head3_coupling(&dir, &exercise, true);
    for (name, md) in [("coupling locked", &locked_md), ("coupling free", &free_md)] {
        assert_eq!(
            between_markers(&docs, name),
            md,
            "docs/sizing.md's {name} block is out of date; replace the lines between its markers with\n{md}"
        );
    }
    let out = derive_file(&root().join("specs/head3_gyro.yaml"), &Limits::default()).unwrap();
    let m = &out.derivation.model;
    let gamma = m.coords.iter().find(|c| c.name == "gamma").unwrap();
    let h = m.params[m.param_index("I_Wzz").unwrap()].value * gamma.nominal_rate.unwrap();
    let at = |c: &Csv, n: &str| c.rows[0][c.index(n)];
    let (c_pt, c_tp) = (at(&locked, "damping_phi_from_theta"), at(&locked, "damping_theta_from_phi"));
    // H times the roll's mean cosine (J0(0.3) = 0.978) and its phi_dot^2-weighted mean (0.989).
    for c in [c_pt, -c_tp] {
        assert!(c < h && c > 0.975 * h, "{c} against H = {h}");
    }
    for n in ["damping_phi_from_phi", "damping_theta_from_theta"] {
        assert!(at(&locked, n).abs() < 1e-4 * h, "{n}");
    }
    let (pt, pp) = (at(&locked, "power_theta"), at(&locked, "power_phi"));
    assert!((pt + pp).abs() < 1e-9 * pt.abs(), "workless: {pt} {pp}");
    assert!(at(&free, "damping_phi_from_phi") > 0.5 * h, "the free cage damps the roll");
    assert!(at(&free, "unexplained_theta") < 0.1);
    // The page's "99.2 % unexplained by its own rate, with it 5.1 %".
    let nod = s(&dir.join("head3-true.csv"));
    let args = ["size", "specs/head3_gyro.yaml", "--motion", &nod, "--derivatives", "none", "--free", "alpha"];
    let own = Csv::parse(&stdout(&gyrodyn(&[&args[..], &["--stops", "--from", "2"]].concat())));
    let shares = [at(&own, "unexplained_theta"), at(&free, "unexplained_theta")].map(|u| format!("{:.1} %", 100.0 * u));
    let shown = docs.split_whitespace().collect::<Vec<_>>().join(" ");
    let claim = format!("the pitch's torque is {} unexplained by its own rate; with it, {}.", shares[0], shares[1]);
    assert!(shown.contains(&claim), "docs/sizing.md should say: {claim}");
}
