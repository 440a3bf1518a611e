//! `tephra check`'s time-step report: every sub-model's bound, the controlling one marked,
//! the stability limit and the step the scene uses (docs/stability.md §7).
use tephra_scene::prelude::TimeStep;

/// Prints the step, how it was chosen, and every bound with its value and reason; `<-` marks
/// the smallest (the one `step: auto` takes), `!` each bound a given step exceeds.
pub fn print_time_step(ts: &TimeStep) {
    println!(
        "time step: {:.4e} s ({}), T_R = {:.4e} s ({:.1} steps), T_H = {} at v_max = {:.4} m/s",
        ts.step,
        if ts.auto { "auto" } else { "given" },
        ts.rayleigh_time,
        ts.rayleigh_time / ts.step,
        ts.hertz_time.map_or("n/a".to_string(), |t| format!(
            "{t:.4e} s ({:.1} steps)",
            t / ts.step
        )),
        ts.max_speed
    );
    let controlling = ts.bounds.controlling().map(|b| b.name);
    println!("step bounds:");
    for b in &ts.bounds.bounds {
        let mark = if Some(b.name) == controlling {
            "<-"
        } else if ts.step > b.value_s {
            "! "
        } else {
            "  "
        };
        println!(
            "  {mark} {:<18} {:.4e} s ({:.2} × Δt): {}",
            b.name,
            b.value_s,
            b.value_s / ts.step,
            b.reason
        );
    }
    println!(
        "  neighbour skin       {:.4e} m ({}): a step carries a particle at the expected {:.4} m/s by {:.4e} m, {:.3} of the skin (the run stops at 0.5)",
        ts.skin,
        if ts.skin_given { "given" } else { "auto" },
        ts.travel_speed,
        ts.travel_speed * ts.step,
        ts.travel_speed * ts.step / ts.skin
    );
    if let Some(s) = &ts.bounds.stability {
        println!(
            "  stability limit      {:.4e} s ({:.2} × Δt): {}",
            s.value_s,
            s.value_s / ts.step,
            s.reason
        );
    }
}
