//! Allocation properties: exact round trip over random feasible wrenches, and a feasible,
//! finite, flagged command for any finite request.

use controller::allocation::{forward, inverse, Actuators, Saturation};
use controller::params::Params;
use controller::so3::Vec3;
use proptest::prelude::*;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

#[test]
fn round_trip_wrench_actuators_wrench_over_1e5_random_feasible_wrenches() {
    let p = Params::PAPER;
    let mut rng = ChaCha8Rng::seed_from_u64(0xB1C0);
    let mut worst: f64 = 0.0;
    for _ in 0..100_000 {
        // A feasible wrench is the image of a feasible command (strictly inside the limits).
        let a = Actuators {
            f_l: rng.random_range(0.5..p.f_max),
            f_r: rng.random_range(0.5..p.f_max),
            beta_l: rng.random_range(-p.beta_max..p.beta_max) * 0.999,
            beta_r: rng.random_range(-p.beta_max..p.beta_max) * 0.999,
        };
        let w = forward(&p, &a);
        let alloc = inverse(&p, &w.torque, w.force.z).unwrap();
        assert!(alloc.saturation.is_none(), "{a:?} -> {}", alloc.saturation);
        let back = forward(&p, &alloc.actuators);
        let scale = w.torque.norm() + w.force.norm();
        let err = ((back.torque - w.torque).norm() + (back.force - w.force).norm()) / scale;
        worst = worst.max(err);
        // and the command itself is recovered (the inverse is unique for cos(beta) > 0)
        assert!((alloc.actuators.f_l - a.f_l).abs() < 1e-9 * p.f_max);
        assert!((alloc.actuators.beta_r - a.beta_r).abs() < 1e-9);
    }
    assert!(worst < 1e-9, "worst relative round-trip error {worst:e}");
}

fn within_limits(p: &Params, a: &Actuators) -> bool {
    let tol = 1e-12;
    a.is_finite()
        && a.f_l >= p.f_min - tol
        && a.f_l <= p.f_max + tol
        && a.f_r >= p.f_min - tol
        && a.f_r <= p.f_max + tol
        && a.beta_l.abs() <= p.beta_max + tol
        && a.beta_r.abs() <= p.beta_max + tol
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(20_000))]

    #[test]
    fn any_finite_request_gives_a_feasible_finite_command(
        t1 in -1e4f64..1e4, t2 in -1e4f64..1e4, t3 in -1e4f64..1e4, fz in -1e4f64..1e4,
    ) {
        let p = Params::PAPER;
        let tau = Vec3::new(t1, t2, t3);
        let a = inverse(&p, &tau, fz).unwrap();
        prop_assert!(within_limits(&p, &a.actuators), "{:?}", a.actuators);
        prop_assert!(a.achieved.torque.iter().all(|x| x.is_finite()));
        if a.saturation.is_none() {
            // unsaturated means exact
            let back = forward(&p, &a.actuators);
            prop_assert!((back.torque - tau).norm() <= 1e-9 * (1.0 + tau.norm()));
            prop_assert!((back.force.z - fz).abs() <= 1e-9 * (1.0 + fz.abs()));
        } else {
            // saturated means the request was not realisable exactly
            let u_l = fz / 2.0 + t1 / (2.0 * p.l_m);
            let u_r = fz / 2.0 - t1 / (2.0 * p.l_m);
            let v_l = t2 / (2.0 * p.l_p) - t3 / (2.0 * p.l_m);
            let v_r = t2 / (2.0 * p.l_p) + t3 / (2.0 * p.l_m);
            let ok = |u: f64, v: f64| {
                let f = u.hypot(v);
                u > 0.0 && f >= p.f_min && f <= p.f_max && v.atan2(u).abs() <= p.beta_max
            };
            prop_assert!(!(ok(u_l, v_l) && ok(u_r, v_r)));
        }
    }

    #[test]
    fn extreme_finite_requests_never_give_nan(
        t1 in proptest::num::f64::NORMAL, t2 in proptest::num::f64::NORMAL,
        t3 in proptest::num::f64::NORMAL, fz in proptest::num::f64::NORMAL,
    ) {
        let p = Params::PAPER;
        let a = inverse(&p, &Vec3::new(t1, t2, t3), fz).unwrap();
        prop_assert!(within_limits(&p, &a.actuators), "{:?}", a.actuators);
    }
}

#[test]
fn projection_is_the_nearest_point_of_the_feasible_sector() {
    // Brute force over a fine polar grid of the feasible sector of one rotor.
    let p = Params::PAPER;
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    for _ in 0..200 {
        let u_l: f64 = rng.random_range(-60.0..60.0);
        let v_l: f64 = rng.random_range(-60.0..60.0);
        // choose tau, F_z so that the left rotor asks for (u_l, v_l) and the right is easy
        let (u_r, v_r) = (10.0, 0.0);
        let fz = u_l + u_r;
        let t1 = p.l_m * (u_l - u_r);
        let t2 = p.l_p * (v_l + v_r);
        let t3 = p.l_m * (v_r - v_l);
        let a = inverse(&p, &Vec3::new(t1, t2, t3), fz).unwrap().actuators;
        let d_alloc = (u_l - a.f_l * a.beta_l.cos()).hypot(v_l - a.f_l * a.beta_l.sin());
        let mut d_best = f64::INFINITY;
        for i in 0..=400 {
            let f = p.f_min + (p.f_max - p.f_min) * i as f64 / 400.0;
            for j in 0..=400 {
                let b = -p.beta_max + 2.0 * p.beta_max * j as f64 / 400.0;
                d_best = d_best.min((u_l - f * b.cos()).hypot(v_l - f * b.sin()));
            }
        }
        assert!(
            d_alloc <= d_best + 1e-9,
            "({u_l}, {v_l}): {d_alloc} > {d_best}"
        );
        if u_l.hypot(v_l) > p.f_max && v_l.atan2(u_l).abs() <= p.beta_max {
            assert!(inverse(&p, &Vec3::new(t1, t2, t3), fz)
                .unwrap()
                .saturation
                .has(Saturation::F_L_MAX));
        }
    }
}

#[test]
fn non_finite_request_is_an_error() {
    let p = Params::PAPER;
    assert!(inverse(&p, &Vec3::new(0.0, f64::INFINITY, 0.0), 40.0).is_err());
    assert!(inverse(&p, &Vec3::zeros(), f64::NAN).is_err());
}
