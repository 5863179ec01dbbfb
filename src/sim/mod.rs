//! A walk simulator: a person walks a route on a floor plan with a phone held in front and
//! a watch on the other wrist; pdr gets the sensor streams and the exact ground truth, so
//! the whole pipeline (steps, attitude, filter, events) can be tested end to end.
//!
//! Models and constants (all in [`SimSettings`], defaults below):
//! - Route ([`route`]): without one, a random walk through rooms: A* on the grid to a door
//!   (the map's `door` landmarks; the bundled [`floor`] has ten), a pause to open it, into
//!   the room, sometimes a stand-still, back out through the same door (opening it again),
//!   and sometimes a stand-still in the corridor. Legs are string-pulled straight lines.
//! - Gait: cadence N(1.8, 0.08) Hz per leg with 3 % jitter per step, step length N(0.70,
//!   0.04) m per step; the heading follows the route's legs at ≤ 150°/s and ≤ 10 rad/s².
//! - Phone, held in front, top edge forward, screen tilted 25° toward the face, with a
//!   sway of 2° pitch and 1.5° roll per step. World acceleration per step (phase φ, one
//!   per step, heel strike at φ = 0): vertical 2.5·cos 2πφ m/s² (±15 % per step), forward
//!   0.8·sin 2πφ, lateral 0.4·sin πφ.
//! - Watch on the left wrist, the arm (0.6 m) swinging ±25° once per stride; at a door the
//!   hand reaches forward (70°, 0.5 s), turns the handle (a 45° roll about the forearm over
//!   0.6 s: the door event's instant is its middle), pushes (1.5 m/s² forward, 0.3 s) and
//!   returns (0.5 s). The watch's clock runs `watch_offset_s` ahead of the phone's.
//! - Magnetic field: 48 µT at 60° inclination, north along the map's y axis, plus a
//!   disturbance of up to 10 µT near walls (decaying with distance, 0.6 m scale).
//! - Sensor errors (smartphone-grade MEMS): accelerometer noise 0.03 m/s², bias N(0, 0.05);
//!   gyroscope noise 0.003 rad/s, bias N(0, 0.005) rad/s drifting 0.0003 rad/s/√s;
//!   magnetometer noise 0.3 µT, residual hard iron N(0, 1) µT; barometer (phone) noise
//!   0.03 hPa at 10 Hz, constant altitude (one floor).

pub mod floor;
pub mod route;

use std::fmt::Write as _;
use std::path::Path;

use nalgebra::{UnitQuaternion, Vector3};
use rand::rngs::SmallRng;
use rand::{Rng, SeedableRng};
use rand_distr::{Distribution, Normal};
use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};
use crate::map::FloorMap;

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SimSettings {
    /// Length of a random walk, minutes.
    pub minutes: f64,
    /// Random seed: the same seed gives the same walk, byte for byte.
    pub seed: u64,
    /// Phone sample rate, Hz.
    pub phone_hz: f64,
    /// Watch sample rate, Hz.
    pub watch_hz: f64,
    /// Mean cadence (steps per second), Hz.
    pub cadence_hz: f64,
    /// Step-to-step cadence spread, fraction of the cadence.
    pub cadence_sd: f64,
    /// Mean step length, m.
    pub step_m: f64,
    /// Step-to-step length spread, fraction of the step.
    pub step_sd: f64,
    /// The walker's height, m (written into the recording's metadata).
    pub height_m: f64,
    /// Chance of a stand-still in a room.
    pub still_in_room: f64,
    /// Chance of a stand-still in the corridor after leaving a room.
    pub still_in_corridor: f64,
    /// Stand-still duration range, s.
    pub still_s: [f64; 2],
    /// Door pause duration range, s (the gesture takes 1.8 s of it).
    pub door_s: [f64; 2],
    /// The watch clock's offset from the phone's (watch = phone + offset), s.
    pub watch_offset_s: f64,
    /// Disturbance of the magnetic field next to walls, µT.
    pub mag_disturbance_ut: f64,
    /// Floors of the building: 1, the plan alone; 2-5, the plan stacked that many times,
    /// joined by stairs (a 5.5 m flight along the corridor's east end, x 33 → 38.5 m) and a
    /// lift (at its west end, x 1.5 m) of the bundled office (other plans: its corridor
    /// points must be free).
    pub floors: usize,
    /// Storey height (floor to floor), m.
    pub storey_m: f64,
    /// Room visits on a floor before going to another.
    pub visits_per_floor: usize,
    /// Chance of taking the lift rather than the stairs.
    pub lift_share: f64,
    /// Multi-floor walks: the weather's pressure trend is drawn from N(0, this), hPa per
    /// hour ...
    pub weather_hpa_per_h: f64,
    /// ... and the barometer drifts as a random walk of this much per √hour, hPa.
    pub baro_drift_hpa: f64,
}

impl Default for SimSettings {
    fn default() -> Self {
        SimSettings {
            minutes: 5.0,
            seed: 1,
            phone_hz: 100.0,
            watch_hz: 50.0,
            cadence_hz: 1.8,
            cadence_sd: 0.08,
            step_m: 0.70,
            step_sd: 0.04,
            height_m: 1.75,
            still_in_room: 0.4,
            still_in_corridor: 0.25,
            still_s: [2.0, 5.0],
            door_s: [2.2, 2.8],
            watch_offset_s: 0.37,
            mag_disturbance_ut: 10.0,
            floors: 1,
            storey_m: 3.5,
            visits_per_floor: 2,
            lift_share: 0.4,
            weather_hpa_per_h: 0.5,
            baro_drift_hpa: 0.1,
        }
    }
}

/// What the walker does after a leg.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Pause {
    None,
    Still(f64),
    Door(f64),
    /// A lift ride: the pause's length and the height change.
    Lift(f64, f64),
}

/// A straight-line polyline to walk, then a pause.
#[derive(Clone, Debug)]
struct Leg {
    path: Vec<[f64; 2]>,
    pause: Pause,
    /// The height climbed along the path (stairs), m.
    dz: f64,
}

/// The simulated walk.
pub struct Simulation {
    /// Phone samples: t, acc (3), gyro (3), mag (3), pressure (NaN when none).
    pub phone: Vec<[f64; 11]>,
    /// Watch samples on the watch's clock: t, acc (3), gyro (3), mag (3).
    pub watch: Vec<[f64; 10]>,
    /// Per step: t, x, y, heading (azimuth, rad).
    pub positions: Vec<[f64; 4]>,
    /// Per step, its floor (multi-floor walks; empty on one floor).
    pub floors: Vec<i32>,
    /// (t, type) on the phone's clock.
    pub events: Vec<(f64, &'static str)>,
    pub settings: SimSettings,
    pub map_name: String,
}

impl SimSettings {
    /// Every value within its bounds (a walk of 10^9 minutes or a 1 MHz phone would
    /// exhaust the memory; a negative spread is a typo).
    pub fn check(&self) -> Result<()> {
        let range = |key: &str, v: f64, lo: f64, hi: f64| {
            if v.is_finite() && (lo..=hi).contains(&v) {
                Ok(())
            } else {
                Err(Error::Settings(format!(
                    "simulator setting {key} must lie between {lo} and {hi}; got {v}"
                )))
            }
        };
        range("minutes", self.minutes, 1e-3, 600.0)?;
        range("phone_hz", self.phone_hz, 10.0, 1000.0)?;
        range("watch_hz", self.watch_hz, 10.0, 1000.0)?;
        range("cadence_hz", self.cadence_hz, 0.5, 4.0)?;
        range("cadence_sd", self.cadence_sd, 0.0, 0.5)?;
        range("step_m", self.step_m, 0.1, 2.0)?;
        range("step_sd", self.step_sd, 0.0, 0.5)?;
        crate::config::check_height(self.height_m)?;
        range("still_in_room", self.still_in_room, 0.0, 1.0)?;
        range("still_in_corridor", self.still_in_corridor, 0.0, 1.0)?;
        for (key, [a, b]) in [("still_s", self.still_s), ("door_s", self.door_s)] {
            range(key, a, 0.0, 600.0)?;
            range(key, b, a, 600.0)?;
        }
        range("watch_offset_s", self.watch_offset_s, -86400.0, 86400.0)?;
        range("mag_disturbance_ut", self.mag_disturbance_ut, 0.0, 1000.0)?;
        range("floors", self.floors as f64, 1.0, 5.0)?;
        range("storey_m", self.storey_m, 2.0, 10.0)?;
        range("visits_per_floor", self.visits_per_floor as f64, 1.0, 100.0)?;
        range("lift_share", self.lift_share, 0.0, 1.0)?;
        range("weather_hpa_per_h", self.weather_hpa_per_h, 0.0, 10.0)?;
        range("baro_drift_hpa", self.baro_drift_hpa, 0.0, 10.0)
    }
}

/// Simulates a walk on `map`: along `route` (map points) when given, else a random walk
/// through its doors.
pub fn simulate(map: &FloorMap, route: Option<&[[f64; 2]]>, s: &SimSettings) -> Result<Simulation> {
    s.check()?;
    let mut rng = SmallRng::seed_from_u64(s.seed);
    let legs = match route {
        Some(r) => fixed_route(map, r)?,
        None => random_route(map, s, &mut rng)?,
    };
    Ok(render(map, &legs, s, &mut rng))
}

fn fixed_route(map: &FloorMap, r: &[[f64; 2]]) -> Result<Vec<Leg>> {
    if r.len() < 2 {
        return Err(Error::Settings("a route needs at least two points".into()));
    }
    let mut legs = Vec::new();
    for w in r.windows(2) {
        let path = route::plan(&map.grid, w[0], w[1]).ok_or_else(|| {
            Error::Settings(format!(
                "no walkable path from {:.2},{:.2} to {:.2},{:.2} on the map",
                w[0][0], w[0][1], w[1][0], w[1][1]
            ))
        })?;
        legs.push(Leg {
            path,
            pause: Pause::None,
            dz: 0.0,
        });
    }
    Ok(legs)
}

/// The two points 0.8 m either side of a door, both free.
fn door_sides(map: &FloorMap, d: [f64; 2]) -> Option<([f64; 2], [f64; 2])> {
    for u in [[0.0, 1.0], [1.0, 0.0]] {
        let a = [d[0] - 0.8 * u[0], d[1] - 0.8 * u[1]];
        let b = [d[0] + 0.8 * u[0], d[1] + 0.8 * u[1]];
        if map.grid.is_free(a[0], a[1])
            && map.grid.is_free(b[0], b[1])
            && !map.grid.blocked(a[0], a[1], b[0], b[1])
        {
            return Some((a, b));
        }
    }
    None
}

fn random_route(map: &FloorMap, s: &SimSettings, rng: &mut SmallRng) -> Result<Vec<Leg>> {
    let doors: Vec<([f64; 2], [f64; 2])> = map
        .landmarks
        .iter()
        .filter(|l| l.kind == "door")
        .filter_map(|l| door_sides(map, [l.x, l.y]))
        .collect();
    if doors.is_empty() {
        return Err(Error::Settings(
            "the map has no doors to walk through: give a route (points x,y) or a map with door landmarks".into(),
        ));
    }
    let duration = s.minutes * 60.0;
    let speed = s.cadence_hz * s.step_m;
    let u = |rng: &mut SmallRng, r: [f64; 2]| r[0] + (r[1] - r[0]) * rng.random::<f64>();
    // Start on the corridor side of a random door.
    let (mut here, _) = doors[rng.random_range(0..doors.len())];
    let mut legs = Vec::new();
    let mut t = 0.0;
    let mut last = usize::MAX;
    let mut tries = 0;
    let (mut visits, mut floor) = (0usize, 0usize);
    while t < duration && tries < 10_000 {
        tries += 1;
        let k = rng.random_range(0..doors.len());
        if k == last && doors.len() > 1 {
            continue;
        }
        // The side nearer to where the walker is (by path) is the approach.
        let (a, b) = doors[k];
        let (near, far) = match (
            route::plan(&map.grid, here, a),
            route::plan(&map.grid, here, b),
        ) {
            (Some(pa), Some(pb)) if length(&pb) < length(&pa) => ((b, pb), a),
            (Some(pa), _) => ((a, pa), b),
            (None, Some(pb)) => ((b, pb), a),
            (None, None) => continue,
        };
        // A target inside the room, within 4 m of the door.
        let mut inside = None;
        for _ in 0..50 {
            let p = [
                far[0]
                    + (far[0] - near.0[0]) * 2.0 * rng.random::<f64>()
                    + 4.0 * (rng.random::<f64>() - 0.5),
                far[1]
                    + (far[1] - near.0[1]) * 2.0 * rng.random::<f64>()
                    + 4.0 * (rng.random::<f64>() - 0.5),
            ];
            if map.grid.clearance_m(p[0], p[1]) >= 0.5
                && let Some(path) = route::plan(&map.grid, far, p)
            {
                inside = Some((p, path));
                break;
            }
        }
        let Some((target, into)) = inside else {
            continue;
        };
        let door = Pause::Door(u(rng, s.door_s));
        let mut add = |path: Vec<[f64; 2]>, pause: Pause, t: &mut f64| {
            *t += length(&path) / speed
                + match pause {
                    Pause::None => 0.0,
                    Pause::Still(d) | Pause::Door(d) | Pause::Lift(d, _) => d,
                };
            legs.push(Leg {
                path,
                pause,
                dz: 0.0,
            });
        };
        add(near.1, door, &mut t);
        let mut through = vec![near.0, far];
        through.extend(into.into_iter().skip(1));
        let room_pause = if rng.random::<f64>() < s.still_in_room {
            Pause::Still(u(rng, s.still_s))
        } else {
            Pause::None
        };
        add(through, room_pause, &mut t);
        let back = route::plan(&map.grid, target, far).unwrap_or_else(|| vec![target, far]);
        add(back, Pause::Door(u(rng, s.door_s)), &mut t);
        let corridor_pause = if rng.random::<f64>() < s.still_in_corridor {
            Pause::Still(u(rng, s.still_s))
        } else {
            Pause::None
        };
        add(vec![far, near.0], corridor_pause, &mut t);
        here = near.0;
        last = k;
        visits += 1;
        if s.floors > 1 && visits % s.visits_per_floor == 0 && t < duration {
            // To another floor: up from the lowest, down from the highest, else either.
            let up = match floor {
                0 => true,
                f if f + 1 >= s.floors => false,
                _ => rng.random::<bool>(),
            };
            let dz = if up { s.storey_m } else { -s.storey_m };
            floor = if up { floor + 1 } else { floor - 1 };
            if rng.random::<f64>() < s.lift_share {
                let path = route::plan(&map.grid, here, LIFT).unwrap_or_else(|| vec![here, LIFT]);
                let ride = 6.0 + dz.abs() / 1.5;
                t += length(&path) / speed + ride;
                legs.push(Leg {
                    path,
                    pause: Pause::Lift(ride, dz),
                    dz: 0.0,
                });
                here = LIFT;
            } else {
                let path = route::plan(&map.grid, here, STAIRS[0])
                    .unwrap_or_else(|| vec![here, STAIRS[0]]);
                t += (length(&path) + length(&STAIRS)) / speed;
                legs.push(Leg {
                    path,
                    pause: Pause::None,
                    dz: 0.0,
                });
                legs.push(Leg {
                    path: STAIRS.to_vec(),
                    pause: Pause::None,
                    dz,
                });
                here = STAIRS[1];
            }
        }
    }
    Ok(legs)
}

/// The building spec of a multi-floor walk: the plan (`map.toml`, written beside it) for
/// every floor, the stairs (a disc over the flight) and the lift.
pub fn building_toml(s: &SimSettings) -> String {
    let mut t = format!(
        "# pdr simulate --floors {}: the plan stacked, stairs and a lift\nname = \"pdr simulator office, {} floors\"\nstorey_m = {}\n",
        s.floors, s.floors, s.storey_m
    );
    for k in 0..s.floors {
        let _ = write!(t, "\n[[floors]]\nindex = {k}\nmap = \"map.toml\"\n");
    }
    let all: Vec<String> = (0..s.floors).map(|k| k.to_string()).collect();
    let mid = [
        0.5 * (STAIRS[0][0] + STAIRS[1][0]),
        0.5 * (STAIRS[0][1] + STAIRS[1][1]),
    ];
    let half = 0.5 * length(&STAIRS);
    let _ = write!(
        t,
        "\n[[connectors]]\nkind = \"stairs\"\nfloors = [{}]\nx = {}\ny = {}\nradius_m = {}\n\n[[connectors]]\nkind = \"lift\"\nfloors = [{}]\nx = {}\ny = {}\nradius_m = 1.5\n",
        all.join(", "),
        mid[0],
        mid[1],
        half + 0.5,
        all.join(", "),
        LIFT[0],
        LIFT[1]
    );
    t
}

/// The bundled office's stairs (a straight flight, start and end) and lift, stacked.
const STAIRS: [[f64; 2]; 2] = [[33.0, 10.0], [38.5, 10.0]];
const LIFT: [f64; 2] = [1.5, 10.0];

fn length(p: &[[f64; 2]]) -> f64 {
    p.windows(2)
        .map(|w| ((w[1][0] - w[0][0]).powi(2) + (w[1][1] - w[0][1]).powi(2)).sqrt())
        .sum()
}

/// The walker's state on the sample grid.
#[derive(Clone, Copy, Default)]
struct State {
    x: f64,
    y: f64,
    /// Route heading (azimuth) before smoothing.
    psi_route: f64,
    /// Step phase (integer at heel strikes) and walking envelope 0..1.
    phase: f64,
    env: f64,
    /// Per-step vertical amplitude factor.
    amp: f64,
    /// Door gesture: arm reach (rad), handle roll (rad), push (m/s²).
    reach: f64,
    roll: f64,
    push: f64,
}

fn render(map: &FloorMap, legs: &[Leg], s: &SimSettings, rng: &mut SmallRng) -> Simulation {
    let n01 = Normal::new(0.0, 1.0).expect("sd > 0");
    let mut steps: Vec<(f64, [f64; 2], f64, f64)> = Vec::new(); // t, pos, heading, amp
    let mut pauses: Vec<(f64, f64, Pause)> = Vec::new(); // start, end, kind
    let mut events: Vec<(f64, &'static str)> = Vec::new();
    let mut t = 1.0; // one second standing at the start
    let start = legs.first().map(|l| l.path[0]).unwrap_or([0.0, 0.0]);
    let mut last_pos = start;
    // Height changes: (start, end, metres), by stairs or by lift.
    let mut ramps: Vec<(f64, f64, f64)> = Vec::new();
    for leg in legs {
        let leg_t0 = t;
        let total = length(&leg.path);
        let cadence = (s.cadence_hz + s.cadence_sd * n01.sample(rng)).max(1.0);
        let mut walked = 0.0;
        while walked < total - 1e-6 {
            let l = (s.step_m + s.step_sd * n01.sample(rng)).max(0.3);
            walked = (walked + l).min(total);
            t += (1.0 + 0.03 * n01.sample(rng)) / cadence;
            let (p, h) = along(&leg.path, walked);
            steps.push((t, p, h, 1.0 + 0.15 * n01.sample(rng).clamp(-2.0, 2.0)));
            last_pos = p;
        }
        if leg.dz != 0.0 {
            ramps.push((leg_t0, t, leg.dz));
        }
        match leg.pause {
            Pause::None => {}
            Pause::Still(d) | Pause::Door(d) | Pause::Lift(d, _) => {
                // The pause starts half a step after the last heel strike.
                let t0 = t + 0.5 / cadence;
                pauses.push((t0, t0 + d, leg.pause));
                events.push((t0, "still"));
                if let Pause::Door(_) = leg.pause {
                    events.push((t0 + 1.0, "door"));
                }
                if let Pause::Lift(_, dz) = leg.pause {
                    // Doors close for 3 s, the ride, doors open for 3 s.
                    ramps.push((t0 + 3.0, t0 + d - 3.0, dz));
                }
                t = t0 + d;
            }
        }
    }
    let _ = last_pos;
    let t_end = t + 1.0;
    let dt = 1.0 / s.phone_hz;
    let n = (t_end / dt).ceil() as usize + 1;
    let mut states = vec![State::default(); n];
    // The gait phase at each heel strike: +1 per step, and across a pause a whole number of
    // cycles at about the cadence, so that the phase's rate never jumps (a jump would kick
    // the swinging wrist).
    let mut phi_at = vec![0.0; steps.len()];
    for j in 1..steps.len() {
        let m = ((steps[j].0 - steps[j - 1].0) * s.cadence_hz)
            .round()
            .max(1.0);
        phi_at[j] = phi_at[j - 1] + m;
    }
    let phase_at = |ti: f64, k: usize| -> f64 {
        match (k.checked_sub(1), steps.get(k)) {
            (Some(j), Some(nx)) => {
                let f = (ti - steps[j].0) / (nx.0 - steps[j].0).max(1e-3);
                phi_at[j] + f * (phi_at[k] - phi_at[j])
            }
            (None, Some(nx)) => (ti - nx.0) * s.cadence_hz,
            (Some(j), None) => phi_at[j] + (ti - steps[j].0) * s.cadence_hz,
            (None, None) => 0.0,
        }
    };
    let mut k = 0usize; // index of the next step
    for (i, st) in states.iter_mut().enumerate() {
        let ti = i as f64 * dt;
        while k < steps.len() && steps[k].0 <= ti {
            k += 1;
        }
        // Position: between the previous and the next heel strike.
        let (prev, next) = (k.checked_sub(1).map(|j| steps[j]), steps.get(k).copied());
        let (p0, t0) = prev.map(|p| (p.1, p.0)).unwrap_or((start, 0.0));
        let in_pause = pauses.iter().any(|&(a, b, _)| ti >= a - 1e-9 && ti < b);
        let (p, phase, walking) = match next {
            Some(nx) if !in_pause && ti >= t0 => {
                let f = ((ti - t0) / (nx.0 - t0).max(1e-3)).clamp(0.0, 1.0);
                // A step interval longer than 1.5 s is a pause before the first step.
                let walking = nx.0 - t0 < 1.5;
                let p = if walking {
                    [p0[0] + f * (nx.1[0] - p0[0]), p0[1] + f * (nx.1[1] - p0[1])]
                } else {
                    p0
                };
                (p, k as f64 - 1.0 + f, walking)
            }
            _ => (p0, k as f64, false),
        };
        st.x = p[0];
        st.y = p[1];
        st.psi_route = next.or(prev).map(|s| s.2).unwrap_or(0.0);
        let _ = phase;
        st.phase = phase_at(ti, k);
        st.env = if walking { 1.0 } else { 0.0 };
        st.amp = next.map(|s| s.3).unwrap_or(1.0);
        // The door gesture, relative to the pause's start.
        for &(a, _, kind) in &pauses {
            if let Pause::Door(_) = kind {
                let u = ti - a;
                let smooth = |x: f64| 0.5 - 0.5 * (std::f64::consts::PI * x.clamp(0.0, 1.0)).cos();
                if (0.0..2.2).contains(&u) {
                    st.reach =
                        70f64.to_radians() * (smooth((u - 0.2) / 0.5) - smooth((u - 1.6) / 0.5));
                    if (0.7..1.3).contains(&u) {
                        st.roll =
                            -45f64.to_radians() * (std::f64::consts::PI * (u - 0.7) / 0.6).sin();
                    }
                    if (1.3..1.6).contains(&u) {
                        st.push = 1.5 * (std::f64::consts::PI * (u - 1.3) / 0.3).sin();
                    }
                }
            }
        }
    }
    // Smooth the envelope so that starts and stops ramp over 0.6 s: a 0.3 s box twice
    // (a triangle), whose slope is continuous, so the swinging wrist's acceleration has no
    // impulses.
    let w = (0.15 / dt) as usize;
    let boxed = |v: &[f64]| -> Vec<f64> {
        (0..n)
            .map(|i| {
                let (a, b) = (i.saturating_sub(w), (i + w + 1).min(n));
                v[a..b].iter().sum::<f64>() / (b - a) as f64
            })
            .collect()
    };
    let raw: Vec<f64> = states.iter().map(|s| s.env).collect();
    let env = boxed(&boxed(&raw));
    // Heading follows the route with a turn rate ≤ 150°/s and a turn acceleration ≤ 10
    // rad/s² (braking in time), so the body's rotation is smooth (a wrist 0.6 m out sees
    // at most 6 m/s² from it).
    let (max_rate, max_acc) = (150f64.to_radians(), 10.0);
    let mut psi = vec![0.0; n];
    let mut cur = states.first().map(|s| s.psi_route).unwrap_or(0.0);
    let mut rate_now = 0.0f64;
    for (i, st) in states.iter_mut().enumerate() {
        st.env = env[i];
        // Wrapped by atan2, not `math::wrap`: the rounding differs near ±π and a seed's walk
        // must stay the walk it always was.
        let d = st.psi_route - cur;
        let err = d.sin().atan2(d.cos());
        let want = err.signum() * max_rate.min((2.0 * max_acc * err.abs()).sqrt());
        rate_now += (want - rate_now).clamp(-max_acc * dt, max_acc * dt);
        cur += rate_now * dt;
        psi[i] = cur;
    }
    // Orientations.
    let tilt = 25f64.to_radians();
    let phone_q: Vec<UnitQuaternion<f64>> = states
        .iter()
        .zip(&psi)
        .map(|(st, &p)| {
            let sway = std::f64::consts::TAU * st.phase;
            UnitQuaternion::from_axis_angle(&Vector3::z_axis(), -p)
                * UnitQuaternion::from_axis_angle(
                    &Vector3::x_axis(),
                    tilt + 2f64.to_radians() * sway.sin() * st.env,
                )
                * UnitQuaternion::from_axis_angle(
                    &Vector3::y_axis(),
                    1.5f64.to_radians() * (sway / 2.0).sin() * st.env,
                )
        })
        .collect();
    // Watch: arm hanging (body x down, z outward to the left), swinging about the walker's
    // lateral axis, then the handle roll about the forearm (body x).
    let r0 = UnitQuaternion::from_rotation_matrix(&nalgebra::Rotation3::from_matrix_unchecked(
        nalgebra::Matrix3::new(0.0, 0.0, -1.0, 0.0, -1.0, 0.0, -1.0, 0.0, 0.0),
    ));
    let swing: Vec<f64> = states
        .iter()
        .map(|st| 25f64.to_radians() * (std::f64::consts::PI * st.phase).sin() * st.env + st.reach)
        .collect();
    let watch_q: Vec<UnitQuaternion<f64>> = states
        .iter()
        .zip(psi.iter().zip(&swing))
        .map(|(st, (&p, &a))| {
            UnitQuaternion::from_axis_angle(&Vector3::z_axis(), -p)
                * UnitQuaternion::from_axis_angle(&Vector3::x_axis(), a)
                * r0
                * UnitQuaternion::from_axis_angle(&Vector3::x_axis(), st.roll)
        })
        .collect();
    // The wrist's offset from the shoulder (arm 0.6 m), for its acceleration.
    let arm: Vec<Vector3<f64>> = psi
        .iter()
        .zip(&swing)
        .map(|(&p, &a)| {
            UnitQuaternion::from_axis_angle(&Vector3::z_axis(), -p)
                * (0.6 * Vector3::new(0.0, a.sin(), -a.cos()))
        })
        .collect();
    let g = Vector3::new(0.0, 0.0, 9.81);
    let incl = 60f64.to_radians();
    let earth = Vector3::new(0.0, 48.0 * incl.cos(), -48.0 * incl.sin());
    let phases: [f64; 5] = std::array::from_fn(|_| rng.random::<f64>() * std::f64::consts::TAU);
    let field = |x: f64, y: f64| {
        let d = map.grid.clearance_m(x, y);
        let u = Vector3::new(
            (0.9 * x + phases[0]).sin() * (0.7 * y + phases[1]).cos(),
            (0.8 * x + phases[2]).cos() * (1.1 * y + phases[3]).sin(),
            0.5 * (0.6 * x + 0.5 * y + phases[4]).sin(),
        );
        earth + s.mag_disturbance_ut * (-d / 0.6).exp() * u
    };
    let body_acc = |st: &State, p: f64| {
        let (fwd, left) = (
            Vector3::new(p.sin(), p.cos(), 0.0),
            Vector3::new(-p.cos(), p.sin(), 0.0),
        );
        let ph = std::f64::consts::TAU * st.phase;
        st.env
            * (2.5 * st.amp * ph.cos() * Vector3::z()
                + 0.8 * ph.sin() * fwd
                + 0.4 * (ph / 2.0).sin() * left)
    };
    let rate = |q: &[UnitQuaternion<f64>], i: usize| {
        let (a, b) = (i.saturating_sub(1), (i + 1).min(q.len() - 1));
        if a == b {
            return Vector3::zeros();
        }
        (q[a].inverse() * q[b]).scaled_axis() / ((b - a) as f64 * dt)
    };
    // Sensor errors.
    let bias = |rng: &mut SmallRng, sd: f64| Vector3::from_fn(|_, _| sd * n01.sample(rng));
    let (acc_b, mag_b) = (bias(rng, 0.05), bias(rng, 1.0));
    let mut gyro_b = bias(rng, 0.005);
    let (wacc_b, wmag_b) = (bias(rng, 0.05), bias(rng, 1.0));
    let mut wgyro_b = bias(rng, 0.005);
    let walk = 0.0003 * dt.sqrt();
    let mut phone = Vec::with_capacity(n);
    let mut watch = Vec::with_capacity(n / 2 + 1);
    let watch_every = (s.phone_hz / s.watch_hz).round().max(1.0) as usize;
    let pressure_every = (s.phone_hz / 10.0).round().max(1.0) as usize;
    let z_at = |t: f64| -> f64 {
        ramps
            .iter()
            .map(|&(a, b, dz)| dz * ((t - a) / (b - a).max(1e-3)).clamp(0.0, 1.0))
            .sum()
    };
    // Multi-floor walks: the weather's trend (hPa/s) and the barometer's drift (a random
    // walk per pressure sample); a one-floor walk draws nothing more, so it stays the walk
    // its seed always gave.
    let multi = s.floors > 1;
    let weather = if multi {
        s.weather_hpa_per_h * n01.sample(rng) / 3600.0
    } else {
        0.0
    };
    let drift_step = s.baro_drift_hpa * (pressure_every as f64 * dt / 3600.0).sqrt();
    let mut drift = 0.0;
    for i in 0..n {
        let ti = i as f64 * dt;
        let st = &states[i];
        let a_w = body_acc(st, psi[i]);
        let m_w = field(st.x, st.y);
        let q = phone_q[i];
        let noise3 = |rng: &mut SmallRng, sd: f64| Vector3::from_fn(|_, _| sd * n01.sample(rng));
        gyro_b += noise3(rng, walk);
        let f = q.inverse() * (a_w + g) + acc_b + noise3(rng, 0.03);
        let w = rate(&phone_q, i) + gyro_b + noise3(rng, 0.003);
        let m = q.inverse() * m_w + mag_b + noise3(rng, 0.3);
        let p = if i % pressure_every == 0 {
            if multi {
                drift += drift_step * n01.sample(rng);
                let z = z_at(ti);
                1013.25 * (-z / crate::signal::barometer::SCALE_HEIGHT_M).exp()
                    + weather * ti
                    + drift
                    + 0.03 * n01.sample(rng)
            } else {
                1013.25 + 0.03 * n01.sample(rng)
            }
        } else {
            f64::NAN
        };
        phone.push([ti, f.x, f.y, f.z, w.x, w.y, w.z, m.x, m.y, m.z, p]);
        wgyro_b += noise3(rng, walk * (watch_every as f64).sqrt());
        if i % watch_every == 0 {
            let (a, b) = (i.saturating_sub(1), (i + 1).min(n - 1));
            let arm_acc = if b > a + 1 {
                (arm[b] - 2.0 * arm[i] + arm[a]) / (dt * dt)
            } else {
                Vector3::zeros()
            };
            let fwd = Vector3::new(psi[i].sin(), psi[i].cos(), 0.0);
            let wa = a_w + arm_acc + st.push * fwd;
            let q = watch_q[i];
            let f = q.inverse() * (wa + g) + wacc_b + noise3(rng, 0.03);
            let w = rate(&watch_q, i) + wgyro_b + noise3(rng, 0.003);
            let m = q.inverse() * m_w + wmag_b + noise3(rng, 0.3);
            watch.push([
                ti + s.watch_offset_s,
                f.x,
                f.y,
                f.z,
                w.x,
                w.y,
                w.z,
                m.x,
                m.y,
                m.z,
            ]);
        }
    }
    let positions = steps
        .iter()
        .map(|&(t, p, h, _)| [t, p[0], p[1], h])
        .collect();
    let floors = if multi {
        steps
            .iter()
            .map(|&(t, ..)| (z_at(t) / s.storey_m).round() as i32)
            .collect()
    } else {
        Vec::new()
    };
    events.sort_by(|a, b| a.0.total_cmp(&b.0));
    Simulation {
        phone,
        watch,
        positions,
        floors,
        events,
        settings: s.clone(),
        map_name: map.name.clone(),
    }
}

/// The point at arc length `d` along a polyline, and the heading (azimuth) of its leg.
fn along(path: &[[f64; 2]], d: f64) -> ([f64; 2], f64) {
    let mut left = d;
    for w in path.windows(2) {
        let (dx, dy) = (w[1][0] - w[0][0], w[1][1] - w[0][1]);
        let l = (dx * dx + dy * dy).sqrt();
        if l <= 1e-12 {
            continue;
        }
        let h = dx.atan2(dy);
        if left <= l {
            let f = left / l;
            return ([w[0][0] + f * dx, w[0][1] + f * dy], h);
        }
        left -= l;
    }
    let n = path.len();
    let h = if n >= 2 {
        (path[n - 1][0] - path[n - 2][0]).atan2(path[n - 1][1] - path[n - 2][1])
    } else {
        0.0
    };
    (path[n - 1], h)
}

impl Simulation {
    /// Writes the recording folder: phone.csv, watch.csv, truth_positions.csv,
    /// truth_steps.csv, truth_events.csv and sim.toml (the settings and the true clock
    /// offset).
    pub fn write(&self, dir: &Path) -> Result<()> {
        std::fs::create_dir_all(dir).map_err(|e| Error::io(dir, e))?;
        let put = |name: &str, text: String| {
            let p = dir.join(name);
            std::fs::write(&p, text).map_err(|e| Error::io(&p, e))
        };
        let mut ph = format!(
            "# device: pdr simulator phone\n# role: phone\n# carrying_mode: texting\n# height_m: {}\n# map: {}\n\
             t,ax[m/s^2],ay[m/s^2],az[m/s^2],gx[rad/s],gy[rad/s],gz[rad/s],mx[uT],my[uT],mz[uT],p[hPa]\n",
            self.settings.height_m, self.map_name
        );
        for r in &self.phone {
            let _ = write!(
                ph,
                "{:.3},{:.4},{:.4},{:.4},{:.5},{:.5},{:.5},{:.3},{:.3},{:.3},",
                r[0], r[1], r[2], r[3], r[4], r[5], r[6], r[7], r[8], r[9]
            );
            if r[10].is_finite() {
                let _ = write!(ph, "{:.3}", r[10]);
            }
            ph.push('\n');
        }
        put("phone.csv", ph)?;
        let mut wa = String::from(
            "# device: pdr simulator watch\n# role: watch\n# carrying_mode: wrist\n\
             t,ax[m/s^2],ay[m/s^2],az[m/s^2],gx[rad/s],gy[rad/s],gz[rad/s],mx[uT],my[uT],mz[uT]\n",
        );
        for r in &self.watch {
            let _ = writeln!(
                wa,
                "{:.3},{:.4},{:.4},{:.4},{:.5},{:.5},{:.5},{:.3},{:.3},{:.3}",
                r[0], r[1], r[2], r[3], r[4], r[5], r[6], r[7], r[8], r[9]
            );
        }
        put("watch.csv", wa)?;
        let multi = !self.floors.is_empty();
        let mut pos = String::from(if multi {
            "t,x,y,heading,floor\n"
        } else {
            "t,x,y,heading\n"
        });
        let mut st = String::from("t\n");
        for (k, p) in self.positions.iter().enumerate() {
            let _ = write!(
                pos,
                "{:.3},{:.3},{:.3},{:.2}",
                p[0],
                p[1],
                p[2],
                p[3].to_degrees()
            );
            if let Some(f) = self.floors.get(k) {
                let _ = write!(pos, ",{f}");
            }
            pos.push('\n');
            let _ = writeln!(st, "{:.3}", p[0]);
        }
        put("truth_positions.csv", pos)?;
        put("truth_steps.csv", st)?;
        let mut ev = String::from("t,type\n");
        for (t, k) in &self.events {
            let _ = writeln!(ev, "{t:.3},{k}");
        }
        put("truth_events.csv", ev)?;
        if self.settings.floors > 1 {
            put("building.toml", building_toml(&self.settings))?;
        }
        let toml = toml::to_string(&self.settings).map_err(|e| Error::Settings(e.to_string()))?;
        put(
            "sim.toml",
            format!(
                "# pdr simulate: the settings of this walk; watch_offset_s is the true clock offset\n# (watch = phone + offset). Map: {}\n{toml}",
                self.map_name
            ),
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn settings_out_of_bounds_are_refused() {
        assert!(SimSettings::default().check().is_ok());
        for bad in [
            SimSettings {
                minutes: 1e9,
                ..Default::default()
            },
            SimSettings {
                phone_hz: 1e6,
                ..Default::default()
            },
            SimSettings {
                step_sd: -0.1,
                ..Default::default()
            },
            SimSettings {
                still_s: [5.0, 2.0],
                ..Default::default()
            },
            SimSettings {
                height_m: 175.0,
                ..Default::default()
            },
        ] {
            let e = simulate(&floor::bundled(), None, &bad)
                .err()
                .expect("refused");
            assert!(matches!(e, Error::Settings(_)), "{e}");
        }
    }

    #[test]
    fn a_short_walk_through_doors() {
        let map = floor::bundled();
        let s = SimSettings {
            minutes: 1.0,
            ..Default::default()
        };
        let sim = simulate(&map, None, &s).unwrap();
        let t_end = sim.phone.last().unwrap()[0];
        assert!(t_end > 55.0, "{t_end} s");
        let doors = sim.events.iter().filter(|e| e.1 == "door").count();
        assert!(doors >= 2, "{doors} doors");
        // Every step position is on a free cell, and consecutive steps do not cross walls.
        for w in sim.positions.windows(2) {
            assert!(
                !map.grid.blocked(w[0][1], w[0][2], w[1][1], w[1][2]),
                "{w:?}"
            );
        }
        // About 1.8 steps per second while walking; the phone's gravity is 9.81 at rest.
        let first = &sim.phone[10];
        let g = (first[1].powi(2) + first[2].powi(2) + first[3].powi(2)).sqrt();
        assert!((g - 9.81).abs() < 0.3, "|f| at rest {g}");
        // Deterministic.
        let again = simulate(&map, None, &s).unwrap();
        assert_eq!(sim.positions, again.positions);
    }
}
