//! An independent check of a plan: not the planner's penalty.
//!
//! From the plan's coefficients alone (eq. 2 summed term by term, the derivatives
//! differentiated by hand here), each UAV's path is sampled at 10× the planner's
//! nodes; time is integrated on that grid; the airspeed is the plan's V(τ)
//! polynomial, or the throttle history re-integrated with RK4 in small time steps
//! (the engine lag included); γ, μ come from the air velocity and their rates by
//! central differences in time (the planner differentiates analytically); n_z and
//! φ then follow from the paper's scalar formulas, the thrust from n_x and the
//! polar, the throttle from the engine's inverse. Every limit is checked at every
//! dense sample, every rate between dense samples, the separation of every pair on
//! a 0.1 s grid, and the boundary conditions and slots.

#![allow(dead_code, reason = "each test file uses part of the checker")]

use shipland_planner::plan::{HoldPlan, SpeedProfile};
use shipland_planner::{Arrival, Plan, Problem, UavPlan};

pub const G: f64 = 9.80665;

/// ISA troposphere density, written out again (aero.rs has the same formula).
pub fn density(h: f64) -> f64 {
    let theta = 1.0 - 0.0065 * h / 288.15;
    1.225 * theta.powf(G / (287.052_87 * 0.0065) - 1.0)
}

/// Eq. 2 and its first two derivatives at τ, term by term.
pub fn eq2(a: &[f64], tau: f64) -> [f64; 3] {
    let fact = |k: usize| (1..=k).map(|i| i as f64).product::<f64>();
    let mut out = [0.0; 3];
    for (k, &ak) in a.iter().enumerate() {
        let c = ak * fact(k.saturating_sub(2).max(1)) / fact(k);
        out[0] += c * tau.powi(k as i32);
        if k >= 1 {
            out[1] += c * k as f64 * tau.powi(k as i32 - 1);
        }
        if k >= 2 {
            out[2] += c * (k * (k - 1)) as f64 * tau.powi(k as i32 - 2);
        }
    }
    out
}

/// One dense sample.
#[derive(Clone, Copy, Debug, Default)]
pub struct Sample {
    pub tau: f64,
    pub t: f64,
    pub p: [f64; 3],
    pub vg: [f64; 3],
    pub airspeed: f64,
    pub gamma: f64,
    pub mu: f64,
    pub vdot: f64,
    pub phi: f64,
    pub n_z: f64,
    pub thrust: f64,
    pub delta_t: f64,
    pub cl: f64,
}

/// The plateau law's V(τ), written out here on its own: from v0 to the plateau
/// over [0, up] and from it to vf (slope rate_f at the end) over the last `down`,
/// each a quintic with zero slope and curvature at the plateau and at τ = 0 and
/// zero curvature at τf.
fn plateau([v0, vp, vf, rate_f]: [f64; 4], up: f64, down: f64, tau_f: f64, tau: f64) -> f64 {
    // Quintic through (0: a, 0, 0) and (l: b, m, 0), by its coefficients in u.
    let quintic = |a: f64, b: f64, m: f64, l: f64, u: f64| {
        let (d, ml) = (b - a, m * l);
        let c3 = 10.0 * d - 4.0 * ml;
        let c4 = -15.0 * d + 7.0 * ml;
        let c5 = 6.0 * d - 3.0 * ml;
        let s = u / l;
        a + s * s * s * (c3 + s * (c4 + s * c5))
    };
    if tau < up {
        quintic(v0, vp, 0.0, up, tau)
    } else if tau <= tau_f - down {
        vp
    } else {
        quintic(vp, vf, rate_f, down, tau - (tau_f - down))
    }
}

fn norm(a: [f64; 3]) -> f64 {
    (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]).sqrt()
}

/// Ground speed along unit `t` giving airspeed `va` in wind `w`: the positive root
/// of |s t − w|² = va².
fn ground_speed(t: [f64; 3], va: f64, w: [f64; 3]) -> f64 {
    let b = -2.0 * (t[0] * w[0] + t[1] * w[1] + t[2] * w[2]);
    let c = norm(w).powi(2) - va * va;
    (-b + (b * b - 4.0 * c).sqrt()) / 2.0
}

/// Samples one UAV's plan densely (10 × its node intervals).
pub fn sample(problem: &Problem, u: &UavPlan) -> Vec<Sample> {
    let v = &problem.vehicle;
    let w = problem.wind_mps;
    let n = 10 * (u.path_nodes().len() - 1);
    // After holding orbits the path starts when they end.
    let t0 = u.hold.map_or(0.0, |h| h.exit_s);
    let tau_f = u.tau_f_m;
    let path = |tau: f64| -> ([f64; 3], [f64; 3], [f64; 3]) {
        let e: Vec<[f64; 3]> = u.path_coefficients.iter().map(|a| eq2(a, tau)).collect();
        (
            [e[0][0], e[1][0], e[2][0]],
            [e[0][1], e[1][1], e[2][1]],
            [e[0][2], e[1][2], e[2][2]],
        )
    };
    // Airspeed and time at each dense τ.
    let mut taus = Vec::with_capacity(n + 1);
    let mut speeds = Vec::with_capacity(n + 1);
    let mut times = Vec::with_capacity(n + 1);
    let mut throttles = Vec::with_capacity(n + 1);
    let mut shaft = Vec::with_capacity(n + 1);
    match &u.speed {
        SpeedProfile::Polynomial { .. } | SpeedProfile::Plateau { .. } => {
            let speed_at = |tau: f64| -> f64 {
                match &u.speed {
                    SpeedProfile::Polynomial { coefficients } => eq2(coefficients, tau)[0],
                    SpeedProfile::Plateau {
                        v0_mps,
                        plateau_mps,
                        vf_mps,
                        rate_f,
                        ramp_up_m,
                        ramp_down_m,
                        tau_f_m,
                    } => plateau(
                        [*v0_mps, *plateau_mps, *vf_mps, *rate_f],
                        *ramp_up_m,
                        *ramp_down_m,
                        *tau_f_m,
                        tau,
                    ),
                    SpeedProfile::Throttle { .. } => unreachable!(),
                }
            };
            let mut t = t0;
            let mut prev = 0.0;
            for j in 0..=n {
                let tau = tau_f * j as f64 / n as f64;
                let va = speed_at(tau);
                let (_, p1, _) = path(tau);
                let unit = p1.map(|c| c / norm(p1));
                let rate = norm(p1) / ground_speed(unit, va, w);
                if j > 0 {
                    // Trapezoid with 20 sub-intervals per dense interval.
                    let (a, b) = (tau_f * (j - 1) as f64 / n as f64, tau);
                    let m = 20;
                    let mut sum = 0.5 * (prev + rate);
                    for i in 1..m {
                        let s = a + (b - a) * i as f64 / m as f64;
                        let (_, q1, _) = path(s);
                        let uq = q1.map(|c| c / norm(q1));
                        sum += norm(q1) / ground_speed(uq, speed_at(s), w);
                    }
                    t += sum * (b - a) / m as f64;
                }
                prev = rate;
                taus.push(tau);
                speeds.push(va);
                times.push(t);
            }
        }
        SpeedProfile::Throttle {
            switch_tau_m,
            on,
            off,
            ramp_rate_per_s,
            initial_shaft_fraction,
            ..
        } => {
            // RK4 in time on (τ, V, ν) with dt = 0.01 s, the throttle a function of
            // time after the switch; recorded where τ passes each dense value.
            let dt = 0.01;
            let (mut tau, mut va, mut nu, mut t) = (
                0.0,
                problem.uavs.iter().find(|x| x.name == u.name).unwrap().airspeed_mps,
                *initial_shaft_fraction,
                t0,
            );
            let mut t_switch: Option<f64> = None;
            let throttle = |t: f64, ts: Option<f64>| match ts {
                None => *on,
                Some(ts) => {
                    let moved = ramp_rate_per_s * (t - ts);
                    if off < on {
                        (on - moved).max(*off)
                    } else {
                        (on + moved).min(*off)
                    }
                }
            };
            // State derivative in time.
            let deriv = |tau: f64, va: f64, nu: f64, dtc: f64| -> [f64; 3] {
                let (p, p1, p2) = path(tau.min(tau_f));
                let sp = norm(p1);
                let unit = p1.map(|c| c / sp);
                let vg = ground_speed(unit, va, w);
                let lambda = vg / sp;
                let va_vec = [vg * unit[0] - w[0], vg * unit[1] - w[1], vg * unit[2] - w[2]];
                // Lift from the normal part of λ² x″ + g ẑ (the tangential part of the
                // acceleration along the air velocity does not load the wing).
                let acc = [
                    lambda * lambda * p2[0],
                    lambda * lambda * p2[1],
                    lambda * lambda * p2[2] + G,
                ];
                let e = va_vec.map(|c| c / va);
                let along = acc[0] * e[0] + acc[1] * e[1] + acc[2] * e[2];
                let normal = [acc[0] - along * e[0], acc[1] - along * e[1], acc[2] - along * e[2]];
                let lift = v.mass_kg * norm(normal);
                let qs = 0.5 * density(p[2]) * va * va * v.wing_area_m2;
                let cl = lift / qs;
                let drag = qs * (v.cd0 + v.k_induced * cl * cl);
                let thrust = v.thrust_max_n * nu * nu;
                let vdot = (thrust - drag) / v.mass_kg - G * e[2];
                [lambda, vdot, (dtc - nu) / v.t_delta_s]
            };
            let mut next = 0;
            while next <= n {
                let target = tau_f * next as f64 / n as f64;
                if tau >= target - 1e-9 || tau >= tau_f {
                    taus.push(target);
                    speeds.push(va);
                    times.push(t);
                    throttles.push(throttle(t, t_switch));
                    shaft.push(nu);
                    next += 1;
                    continue;
                }
                if t_switch.is_none() && tau >= *switch_tau_m {
                    t_switch = Some(t);
                }
                let c = throttle(t + 0.5 * dt, t_switch);
                let k1 = deriv(tau, va, nu, c);
                let k2 = deriv(tau + 0.5 * dt * k1[0], va + 0.5 * dt * k1[1], nu + 0.5 * dt * k1[2], c);
                let k3 = deriv(tau + 0.5 * dt * k2[0], va + 0.5 * dt * k2[1], nu + 0.5 * dt * k2[2], c);
                let k4 = deriv(tau + dt * k3[0], va + dt * k3[1], nu + dt * k3[2], c);
                let mut h = dt;
                // Land exactly on the next dense τ (linear in the last step).
                let dtau = dt / 6.0 * (k1[0] + 2.0 * k2[0] + 2.0 * k3[0] + k4[0]);
                if tau + dtau > target {
                    h = dt * (target - tau) / dtau;
                }
                let r = h / dt;
                tau += r * dtau;
                va += h / 6.0 * (k1[1] + 2.0 * k2[1] + 2.0 * k3[1] + k4[1]);
                nu += h / 6.0 * (k1[2] + 2.0 * k2[2] + 2.0 * k3[2] + k4[2]);
                t += h;
            }
        }
    }
    // Inverse dynamics on the dense grid, rates by central differences in time.
    let mut out: Vec<Sample> = (0..=n)
        .map(|j| {
            let (p, p1, _) = path(taus[j]);
            let unit = p1.map(|c| c / norm(p1));
            let vg = ground_speed(unit, speeds[j], w);
            let vgv = unit.map(|c| c * vg);
            let va = [vgv[0] - w[0], vgv[1] - w[1], vgv[2] - w[2]];
            Sample {
                tau: taus[j],
                t: times[j],
                p,
                vg: vgv,
                airspeed: norm(va),
                gamma: va[2].atan2((va[0] * va[0] + va[1] * va[1]).sqrt()),
                mu: va[1].atan2(va[0]),
                ..Default::default()
            }
        })
        .collect();
    let mut nus = vec![0.0; n + 1];
    for j in 0..=n {
        let (a, b) = (j.saturating_sub(1), (j + 1).min(n));
        let dt = out[b].t - out[a].t;
        let mut dmu = out[b].mu - out[a].mu;
        if dmu > std::f64::consts::PI {
            dmu -= 2.0 * std::f64::consts::PI;
        }
        if dmu < -std::f64::consts::PI {
            dmu += 2.0 * std::f64::consts::PI;
        }
        let (gdot, mudot, vdot) = (
            (out[b].gamma - out[a].gamma) / dt,
            dmu / dt,
            (out[b].airspeed - out[a].airspeed) / dt,
        );
        let s = &mut out[j];
        let (vv, g) = (s.airspeed, s.gamma);
        // The paper: n_z cos φ = V γ̇/g + cos γ, n_z sin φ = −V μ̇ cos γ / g.
        let c = vv * gdot / G + g.cos();
        let sn = -vv * mudot * g.cos() / G;
        s.phi = sn.atan2(c);
        s.n_z = (c * c + sn * sn).sqrt();
        s.vdot = vdot;
        let qs = 0.5 * density(s.p[2]) * vv * vv * v.wing_area_m2;
        s.cl = s.n_z * v.mass_kg * G / qs;
        let drag = qs * (v.cd0 + v.k_induced * s.cl * s.cl);
        let n_x = vdot / G + g.sin();
        s.thrust = v.mass_kg * G * n_x + drag;
        nus[j] = s.thrust.signum() * (s.thrust.abs() / v.thrust_max_n).sqrt();
    }
    for j in 0..=n {
        out[j].delta_t = if throttles.is_empty() {
            let (a, b) = (j.saturating_sub(1), (j + 1).min(n));
            nus[j] + v.t_delta_s * (nus[b] - nus[a]) / (out[b].t - out[a].t)
        } else {
            throttles[j]
        };
        if !shaft.is_empty() {
            // The throttle law's thrust is the engine's, not the path's need.
            out[j].thrust = v.thrust_max_n * shaft[j] * shaft[j];
        }
    }
    out
}

/// Holding orbits integrated on their own (RK4 in time, 0.01 s, recorded every
/// 0.1 s and at the end) from the UAV's start, at the hold's bank and airspeed in
/// the problem's wind: ṗ = V (cos μ, sin μ, 0) + w, μ̇ = −g tan φ / V.
pub fn hold_samples(problem: &Problem, u: &UavPlan, h: &HoldPlan) -> Vec<Sample> {
    let start = problem.uavs.iter().find(|x| x.name == u.name).unwrap();
    let w = problem.wind_mps;
    let (va, phi) = (h.airspeed_mps, h.bank_deg.to_radians());
    let mudot = -G * phi.tan() / va;
    let (mut p, mut mu) = (start.position_m, start.mu_deg.to_radians());
    let f = |mu: f64| [va * mu.cos() + w[0], va * mu.sin() + w[1], w[2]];
    let dt = 0.01;
    let steps = (h.exit_s / dt).round() as usize;
    let mut out = Vec::new();
    for k in 0..=steps {
        let t = if k == steps { h.exit_s } else { k as f64 * dt };
        if k % 10 == 0 || k == steps {
            out.push(Sample {
                t,
                p,
                vg: f(mu),
                airspeed: va,
                mu,
                phi,
                n_z: 1.0 / phi.cos(),
                ..Default::default()
            });
        }
        let step = if k + 1 == steps { h.exit_s - t } else { dt };
        if k < steps {
            // μ is linear in t: RK4 on p with μ at the stage times.
            let (k1, k2, k4) = (f(mu), f(mu + 0.5 * step * mudot), f(mu + step * mudot));
            for c in 0..3 {
                p[c] += step / 6.0 * (k1[c] + 4.0 * k2[c] + k4[c]);
            }
            mu += step * mudot;
        }
    }
    out
}

/// What the check found wrong (empty: the plan holds).
pub fn check(problem: &Problem, plan: &Plan) -> Vec<String> {
    let v = &problem.vehicle;
    let mut bad = Vec::new();
    // Differences in time of samples 1/10 of a node apart: a small allowance for
    // the finite differences (the planner's margin is 3 % of each span).
    let slack = 0.005;
    let within = |bad: &mut Vec<String>, what: &str, name: &str, t: f64, x: f64, lo: f64, hi: f64| {
        let s = slack * (hi - lo).abs().max(1e-9);
        if !(x >= lo - s && x <= hi + s) {
            bad.push(format!("{name}: {what} = {x:.4} at t = {t:.2} s outside [{lo}, {hi}]"));
        }
    };
    let mut tracks = Vec::new();
    for u in &plan.uavs {
        let mut s = sample(problem, u);
        let nm = u.name.as_str();
        // Holding orbits: within the limits, the plan's samples of them on the
        // orbit integrated here, the path starting where they end.
        let held = u.hold.map(|h| (h, hold_samples(problem, u, &h)));
        if let Some((h, hs)) = &held {
            let x = hs[0];
            within(
                &mut bad,
                "hold bank [deg]",
                nm,
                0.0,
                h.bank_deg.abs(),
                0.0,
                v.phi_max_deg,
            );
            within(&mut bad, "hold n_z", nm, 0.0, x.n_z, v.n_z_min, v.n_z_max);
            within(
                &mut bad,
                "hold airspeed",
                nm,
                0.0,
                h.airspeed_mps,
                v.airspeed_min_mps,
                v.airspeed_max_mps,
            );
            let qs = 0.5 * density(x.p[2]) * h.airspeed_mps * h.airspeed_mps * v.wing_area_m2;
            let cl = x.n_z * v.mass_kg * G / qs;
            within(&mut bad, "hold C_L", nm, 0.0, cl, 0.0, v.cl_max);
            within(
                &mut bad,
                "hold thrust",
                nm,
                0.0,
                qs * (v.cd0 + v.k_induced * cl * cl),
                0.0,
                v.thrust_max_n,
            );
            for node in &u.nodes[..h.samples] {
                let j = hs.partition_point(|y| y.t < node.time_s - 1e-9).min(hs.len() - 1);
                let y = if (hs[j].t - node.time_s).abs() < 1e-9 {
                    Some(hs[j])
                } else {
                    None
                };
                if let Some(y) = y {
                    let e = norm([
                        node.position_m[0] - y.p[0],
                        node.position_m[1] - y.p[1],
                        node.position_m[2] - y.p[2],
                    ]);
                    if e > 0.01 {
                        bad.push(format!(
                            "{nm}: the hold's node at {:.2} s is {e:.3} m off its orbit",
                            node.time_s
                        ));
                    }
                }
            }
            let end = hs[hs.len() - 1];
            let e = norm([end.p[0] - h.exit_m[0], end.p[1] - h.exit_m[1], end.p[2] - h.exit_m[2]]);
            if e > 0.01 || (end.t - h.exit_s).abs() > 1e-9 {
                bad.push(format!("{nm}: the orbits end {e:.3} m from where the plan says"));
            }
        }
        // Skip the first and last sample for the differentiated quantities (one-sided there).
        for x in &s[1..s.len() - 1] {
            within(&mut bad, "n_z", nm, x.t, x.n_z, v.n_z_min, v.n_z_max);
            within(
                &mut bad,
                "bank [deg]",
                nm,
                x.t,
                x.phi.to_degrees(),
                -v.phi_max_deg,
                v.phi_max_deg,
            );
            within(&mut bad, "throttle", nm, x.t, x.delta_t, v.delta_t_min, v.delta_t_max);
            within(
                &mut bad,
                "airspeed",
                nm,
                x.t,
                x.airspeed,
                v.airspeed_min_mps,
                v.airspeed_max_mps,
            );
            within(
                &mut bad,
                "V̇",
                nm,
                x.t,
                x.vdot,
                -v.acceleration_max_mps2,
                v.acceleration_max_mps2,
            );
            within(&mut bad, "C_L", nm, x.t, x.cl, -10.0, v.cl_max);
            within(&mut bad, "thrust", nm, x.t, x.thrust, -1e9, v.thrust_max_n);
            within(
                &mut bad,
                "height",
                nm,
                x.t,
                x.p[2],
                problem.altitude_floor_m,
                problem.altitude_ceiling_m,
            );
            within(
                &mut bad,
                "climb rate",
                nm,
                x.t,
                x.vg[2],
                -v.sink_rate_max_mps,
                v.climb_rate_max_mps,
            );
        }
        // Rates over 5 dense samples (half a node interval): the finite-difference
        // noise of n_z and φ averaged out.
        let step = 5;
        for k in (1..s.len() - 1 - step).step_by(step) {
            let (a, b) = (&s[k], &s[k + step]);
            let dt = b.t - a.t;
            within(
                &mut bad,
                "ṅ_z",
                nm,
                a.t,
                (b.n_z - a.n_z) / dt,
                -v.n_z_rate_max_per_s,
                v.n_z_rate_max_per_s,
            );
            within(
                &mut bad,
                "φ̇ [deg/s]",
                nm,
                a.t,
                (b.phi - a.phi).to_degrees() / dt,
                -v.roll_rate_max_deg_s,
                v.roll_rate_max_deg_s,
            );
            within(
                &mut bad,
                "δ̇T",
                nm,
                a.t,
                (b.delta_t - a.delta_t) / dt,
                -v.delta_t_rate_max_per_s,
                v.delta_t_rate_max_per_s,
            );
        }
        // Boundary conditions: the start (where the holding orbits end, if any), and
        // the arrival at the point along its direction.
        let mut start = problem.uavs.iter().find(|x| x.name == u.name).unwrap().clone();
        if let Some((_, hs)) = &held {
            start.position_m = hs[hs.len() - 1].p;
            start.mu_deg = hs[hs.len() - 1].mu.to_degrees();
        }
        let first = s[0];
        let last = s[s.len() - 1];
        let d0 = norm([
            first.p[0] - start.position_m[0],
            first.p[1] - start.position_m[1],
            first.p[2] - start.position_m[2],
        ]);
        if d0 > 1e-6 {
            bad.push(format!("{nm}: starts {d0} m from its start"));
        }
        if (first.airspeed - start.airspeed_mps).abs() > 1e-6 {
            bad.push(format!(
                "{nm}: starts at {} m/s, not {}",
                first.airspeed, start.airspeed_mps
            ));
        }
        let heading_error = (first.mu - start.mu_deg.to_radians()).sin().abs();
        if heading_error > 1e-6 {
            bad.push(format!(
                "{nm}: starts with heading {} deg, not {}",
                first.mu.to_degrees(),
                start.mu_deg
            ));
        }
        let point = problem.arrival_point_m();
        let df = norm([last.p[0] - point[0], last.p[1] - point[1], last.p[2] - point[2]]);
        if df > 1e-6 {
            bad.push(format!("{nm}: ends {df} m from the arrival point"));
        }
        let dir = problem.arrival_direction(&u.name).unwrap();
        let vgn = norm(last.vg);
        let cos = (last.vg[0] * dir[0] + last.vg[1] * dir[1] + last.vg[2] * dir[2]) / vgn;
        if cos < (0.01f64).to_radians().cos() {
            bad.push(format!(
                "{nm}: arrives {:.3} deg off its direction",
                cos.min(1.0).acos().to_degrees()
            ));
        }
        if (last.t - u.arrival_time_s).abs() > 0.05 {
            bad.push(format!(
                "{nm}: arrives at {:.3} s by this check, {:.3} s by the plan",
                last.t, u.arrival_time_s
            ));
        }
        let follow = match &problem.arrival {
            Arrival::Glideslope { length_m, .. } => *length_m,
            Arrival::Coordinated { .. } => 0.0,
        };
        if let Some((_, hs)) = held {
            // The orbits before the path, for the separation.
            s = hs[..hs.len() - 1].iter().copied().chain(s).collect();
        }
        tracks.push((u.name.clone(), s, dir, follow));
    }
    // Slots: consecutive arrivals in landing order Δ apart.
    let tol = problem.schedule.tolerance_s + 0.05;
    let arrival = |name: &str| {
        tracks
            .iter()
            .find(|t| t.0 == name)
            .map(|t| t.1[t.1.len() - 1].t)
            .unwrap()
    };
    for w in plan.landing_order.windows(2) {
        let gap = arrival(&w[1]) - arrival(&w[0]);
        if (gap - problem.schedule.interval_s).abs() > tol {
            bad.push(format!(
                "{} lands {gap:.3} s after {}, not {} s",
                w[1], w[0], problem.schedule.interval_s
            ));
        }
    }
    if let Some(first) = problem.schedule.first_arrival_s {
        let t = arrival(&plan.landing_order[0]);
        if (t - first).abs() > tol {
            bad.push(format!(
                "{} arrives at {t:.3} s, not at {first} s",
                plan.landing_order[0]
            ));
        }
    }
    // Separation on a 0.1 s grid.
    let at = |s: &[Sample], dir: [f64; 3], follow: f64, t: f64| -> Option<[f64; 3]> {
        let last = s[s.len() - 1];
        if t > last.t {
            let vg = norm(last.vg);
            let d = vg * (t - last.t);
            return (d <= follow).then(|| [last.p[0] + dir[0] * d, last.p[1] + dir[1] * d, last.p[2] + dir[2] * d]);
        }
        let j = s.partition_point(|x| x.t < t).clamp(1, s.len() - 1);
        let (a, b) = (&s[j - 1], &s[j]);
        let r = (t - a.t) / (b.t - a.t);
        Some([
            a.p[0] + r * (b.p[0] - a.p[0]),
            a.p[1] + r * (b.p[1] - a.p[1]),
            a.p[2] + r * (b.p[2] - a.p[2]),
        ])
    };
    let exempt = match &problem.arrival {
        Arrival::Coordinated {
            point_m,
            exempt_radius_m,
            ..
        } => Some((*point_m, *exempt_radius_m)),
        Arrival::Glideslope { .. } => None,
    };
    let near = |p: [f64; 3]| exempt.is_some_and(|(c, r)| norm([p[0] - c[0], p[1] - c[1], p[2] - c[2]]) <= r);
    for a in 0..tracks.len() {
        for b in a + 1..tracks.len() {
            let mut least = f64::INFINITY;
            let mut k = 0;
            loop {
                let t = k as f64 * 0.1;
                let (pa, pb) = (
                    at(&tracks[a].1, tracks[a].2, tracks[a].3, t),
                    at(&tracks[b].1, tracks[b].2, tracks[b].3, t),
                );
                let (Some(pa), Some(pb)) = (pa, pb) else {
                    if t > tracks[a].1.last().unwrap().t + 100.0 && t > tracks[b].1.last().unwrap().t + 100.0 {
                        break;
                    }
                    k += 1;
                    continue;
                };
                if !(near(pa) && near(pb)) {
                    least = least.min(norm([pa[0] - pb[0], pa[1] - pb[1], pa[2] - pb[2]]));
                }
                k += 1;
            }
            if least < problem.separation_m {
                bad.push(format!(
                    "{} & {}: {least:.2} m apart, less than {} m",
                    tracks[a].0, tracks[b].0, problem.separation_m
                ));
            }
        }
    }
    bad
}

/// The sample problem (models/planning/formation_3uav_problem.ron).
pub fn formation() -> Problem {
    Problem::from_ron_str(
        include_str!("../../../../models/planning/formation_3uav_problem.ron"),
        concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../../models/planning/formation_3uav_problem.ron"
        ),
    )
    .unwrap()
}

/// The sample problem with two more UAVs behind the three: a 5-UAV formation.
pub fn formation_5() -> Problem {
    let mut p = formation();
    for (name, y, z) in [("uav4", 300.0, 120.0), ("uav5", -300.0, 80.0)] {
        p.uavs.push(shipland_planner::UavStart {
            name: name.to_string(),
            position_m: [-3700.0, y, z],
            airspeed_mps: 25.0,
            gamma_deg: 0.0,
            mu_deg: 0.0,
        });
    }
    p
}
