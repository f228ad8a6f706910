use gyrodyn_deriver::*;
fn main() {
    let path = std::env::args().nth(1).unwrap();
    let t = std::time::Instant::now();
    let m = spec::load_spec(std::path::Path::new(&path), &yaml::Limits::default()).unwrap_or_else(|e| panic!("{e}"));
    let d = lagrange::derive(m, 2_000_000).unwrap();
    let el = t.elapsed();
    for (i, tau) in d.tau.iter().enumerate() {
        let names: Vec<String> = tau
            .terms()
            .iter()
            .map(|(mo, c)| {
                let f: Vec<String> = mo
                    .factors()
                    .iter()
                    .map(
                        |(v, e)| {
                            if *e == 1 { d.model.var_name(*v) } else { format!("{}^{}", d.model.var_name(*v), e) }
                        },
                    )
                    .collect();
                format!("{c}*{}", f.join("*"))
            })
            .collect();
        println!(
            "tau_{} ({} terms) = {}",
            d.model.coords[i].name,
            tau.len(),
            if names.len() < 60 { names.join(" + ") } else { String::new() }
        );
    }
    for c in &d.chains {
        println!("chain {}: {} links", d.model.bodies[c.body].name, c.links.len());
        for l in &c.links {
            println!("   {:?}", l);
        }
    }
    println!("elapsed {:?}", el);
}
