//! The error-state dynamics: continuous `F`, `G`, `Q` and their discretisation (docs/filter.md

use core::marker::PhantomData;

use nalgebra::{Matrix3, SMatrix, SVector, Vector3};
use sins_model::LocalLevel;
use sins_model::earth::WGS84_E2;
use sins_model::frames::{Rotation, Vector};
use sins_model::math;
use sins_model::rotation::skew;

use super::config::ImuErrorModel;
use super::states::{ActiveStates, STATES, StateBlock, StateMatrix, StateVector};
use crate::earth::Earth;

/// The number of noise inputs: gyro, accelerometer white noise; bias and scale-factor drivers.
pub const NOISES: usize = 18;

/// What `F` is evaluated with over one propagation interval: the navigation state and the
/// means, over the interval's samples, of the attitude-dependent terms (ENU/RFU).
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub(crate) struct ModelInputs {
    pub lat_rad: f64,
    pub height_m: f64,
    pub vel_enu: Vector3<f64>,
    /// Mean `C_b^n`.
    pub c_b_n: Matrix3<f64>,
    /// Mean `C_b^n diag(ω_ib^b)`.
    pub c_omega: Matrix3<f64>,
    /// Mean `C_b^n diag(f^b)`.
    pub c_force: Matrix3<f64>,
    /// Mean `f^n = C_b^n f^b`.
    pub force_n: Vector3<f64>,
}

#[inline]
fn set(f: &mut StateMatrix, row: StateBlock, col: StateBlock, m: &Matrix3<f64>) {
    f.fixed_view_mut::<3, 3>(row.offset(), col.offset())
        .copy_from(m);
}

/// `(∂γ/∂L, ∂γ/∂h)` of the Earth's normal gravity, by central differences (±1e-6 rad, ±1 m;
/// exact to rounding for Somigliana's smooth latitude term and quadratic height terms).
fn gravity_gradient(earth: &Earth, lat_rad: f64, height_m: f64) -> (f64, f64) {
    let dl = 1e-6;
    (
        (earth.gravity_magnitude(lat_rad + dl, height_m)
            - earth.gravity_magnitude(lat_rad - dl, height_m))
            / (2.0 * dl),
        0.5 * (earth.gravity_magnitude(lat_rad, height_m + 1.0)
            - earth.gravity_magnitude(lat_rad, height_m - 1.0)),
    )
}

/// The continuous system matrix in ENU/RFU (see the module docs); frozen states have zero rows
/// and columns.
///
/// The latitude derivatives of the radii are kept (`R_N' = R_N e² sin L cos L / (1 − e² sin²L)`,
/// `R_M' = 3 R_M e² sin L cos L / (1 − e² sin²L)`): they change the east-position and
/// transport-rate terms by 0.3% at mid latitudes, more than the other approximations here.
pub(crate) fn continuous_f_enu(
    inputs: &ModelInputs,
    earth: &Earth,
    imu: &ImuErrorModel,
    active: &ActiveStates,
) -> StateMatrix {
    use StateBlock::*;
    let (lat, h, v) = (inputs.lat_rad, inputs.height_m, inputs.vel_enu);
    let eq = earth.quantities(lat, h, &v);
    let (s, c) = math::sin_cos(lat);
    let tan = s / c;
    let sec2 = 1.0 / (c * c);
    let (rm, rn) = (eq.r_m + h, eq.r_n + h);
    let k = WGS84_E2 * s * c / (1.0 - WGS84_E2 * s * s);
    let (drn, drm) = (eq.r_n * k, 3.0 * eq.r_m * k);
    let (ve, vn, vu) = (v.x, v.y, v.z);
    let w = earth.rotation_rad_s;

    let f_rr = Matrix3::new(
        vu / rn - vn * tan / rm + drn * vn / (rn * rm),
        ve * (tan - drn / rn) / rm,
        -ve / rn,
        0.0,
        vu / rm,
        -vn / rm,
        0.0,
        0.0,
        0.0,
    );
    // ∂ω_ie/∂δr: only latitude (δr_N / R_M') moves the Earth rate.
    let d_wie_r = Matrix3::new(0.0, 0.0, 0.0, 0.0, -w * s / rm, 0.0, 0.0, w * c / rm, 0.0);
    // ∂ω_en/∂δr (latitude through δr_N / R_M', height) and ∂ω_en/∂δv.
    let d_wen_r = Matrix3::new(
        0.0,
        vn * drm / (rm * rm * rm),
        vn / (rm * rm),
        0.0,
        -ve * drn / (rn * rn * rm),
        -ve / (rn * rn),
        0.0,
        ve * (sec2 - tan * drn / rn) / (rn * rm),
        -ve * tan / (rn * rn),
    );
    let d_wen_v = Matrix3::new(0.0, -1.0 / rm, 0.0, 1.0 / rn, 0.0, 0.0, tan / rn, 0.0, 0.0);
    let (dg_dl, dg_dh) = gravity_gradient(earth, lat, h);
    let mut d_g = Matrix3::zeros();
    d_g[(2, 1)] = -dg_dl / rm;
    d_g[(2, 2)] = -dg_dh;

    let sv = skew(&v);
    let mut f = StateMatrix::zeros();
    set(&mut f, Position, Position, &f_rr);
    set(&mut f, Position, Velocity, &Matrix3::identity());
    set(
        &mut f,
        Velocity,
        Position,
        &(sv * (d_wie_r * 2.0 + d_wen_r) + d_g),
    );
    set(
        &mut f,
        Velocity,
        Velocity,
        &(sv * d_wen_v - skew(&(eq.w_ie * 2.0 + eq.w_en))),
    );
    set(&mut f, Velocity, Attitude, &skew(&inputs.force_n));
    set(&mut f, Attitude, Position, &(d_wie_r + d_wen_r));
    set(&mut f, Attitude, Velocity, &d_wen_v);
    set(&mut f, Attitude, Attitude, &(-skew(&eq.w_in())));
    if active.contains(GyroBias) {
        set(&mut f, Attitude, GyroBias, &(-inputs.c_b_n));
    }
    if active.contains(AccelBias) {
        set(&mut f, Velocity, AccelBias, &inputs.c_b_n);
    }
    if active.contains(GyroScale) {
        set(&mut f, Attitude, GyroScale, &(-inputs.c_omega));
    }
    if active.contains(AccelScale) {
        set(&mut f, Velocity, AccelScale, &inputs.c_force);
    }
    let decay = decay_rates(imu, active);
    for k in 0..STATES {
        f[(k, k)] -= decay[k];
    }
    f
}

/// The diagonal of `G Q Gᵀ` (see the module docs): ARW², VRW² on attitude and velocity, the
/// Gauss-Markov drivers on the sensor states, the time offset's random walk squared
/// (`time_offset_psd`, a GNSS property outside the inertial model of [`continuous_model`]), zero
/// elsewhere and on frozen states.
pub(crate) fn process_noise_diagonal(
    imu: &ImuErrorModel,
    active: &ActiveStates,
    time_offset_psd: f64,
) -> StateVector {
    use StateBlock::*;
    let mut q = StateVector::zeros();
    if active.contains(TimeOffset) {
        q[TimeOffset.offset()] = time_offset_psd;
    }
    for (block, psd) in [
        (Velocity, imu.accel_vrw * imu.accel_vrw),
        (Attitude, imu.gyro_arw * imu.gyro_arw),
        (GyroBias, imu.gyro_bias.driving_psd()),
        (AccelBias, imu.accel_bias.driving_psd()),
        (GyroScale, imu.gyro_scale.driving_psd()),
        (AccelScale, imu.accel_scale.driving_psd()),
    ] {
        if active.contains(block) {
            for i in 0..3 {
                q[block.offset() + i] = psd;
            }
        }
    }
    q
}

/// The decay rates `1/τ` of the Gauss-Markov sensor states (zero for random constants, the
/// navigation states and frozen states), in state order.
pub(crate) fn decay_rates(imu: &ImuErrorModel, active: &ActiveStates) -> StateVector {
    use StateBlock::*;
    let mut beta = StateVector::zeros();
    for (block, process) in [
        (GyroBias, &imu.gyro_bias),
        (AccelBias, &imu.accel_bias),
        (GyroScale, &imu.gyro_scale),
        (AccelScale, &imu.accel_scale),
    ] {
        if active.contains(block) {
            for i in 0..3 {
                beta[block.offset() + i] = process.decay_rate();
            }
        }
    }
    beta
}

/// The scalings of a Gauss-Markov column over one interval, `x = T/τ`:
/// `g₁ = (1 − e⁻ˣ)/x`, `h = (x − 1 + e⁻ˣ)/x²`, `m = (1 − e⁻ˣ)²/(2x²)`, `d = e⁻ˣ`,
/// `s = 1 − e⁻²ˣ` (each tends to its Taylor limit 1, ½, ½, 1, 0 at `x = 0`).
#[derive(Clone, Copy, Debug, PartialEq)]
struct DecayScaling {
    g1: f64,
    h: f64,
    m: f64,
    d: f64,
    s: f64,
}

impl DecayScaling {
    fn new(x: f64) -> Self {
        if x < 1e-4 {
            // Series: the closed forms lose digits to cancellation here.
            return Self {
                g1: 1.0 - x / 2.0 + x * x / 6.0,
                h: 0.5 - x / 6.0 + x * x / 24.0,
                m: 0.5 - x / 2.0 + 7.0 * x * x / 24.0,
                d: 1.0 - x + x * x / 2.0,
                s: 2.0 * x - 2.0 * x * x,
            };
        }
        let em1 = math::exp_m1(-x);
        Self {
            g1: -em1 / x,
            h: (x + em1) / (x * x),
            m: em1 * em1 / (2.0 * x * x),
            d: 1.0 + em1,
            s: -math::exp_m1(-2.0 * x),
        }
    }
}

/// The transition matrix and the discrete process noise over `T = t_s` with `F` held constant
/// (docs/filter.md §8.3.3), `Q` diagonal (`q_diag`) and the Gauss-Markov decay rates `decay`
/// (the diagonal of `F` on those states):
///
/// * every state but the Gauss-Markov ones: `Φ = I + F T + ½ (F T)²`,
///   `Q_d = Q T + ½ T² (F Q + Q Fᵀ)`;
/// * a Gauss-Markov state `j` with `x = T/τ_j`, exactly in its own dynamics:
///   `Φ_jj = e⁻ˣ`, `Q_d,jj = σ² (1 − e⁻²ˣ)` (`q_j = 2σ²/τ`), and in its coupling column `B`
///   into the navigation states `A`: `Φ_·j = B T g₁(x) + A B T² h(x)`,
///   `Q_d,·j = B q_j T² m(x)` (the integrals of `e^{A(T−s)} B e^{−s/τ}` to the order kept).
///
/// The expansion alone is unstable once `T > 2τ` (`|1 − x + x²/2| > 1`); this form is exact in
/// `τ`, so any `τ > 0` is stable.
pub(crate) fn discretize(
    f: &StateMatrix,
    q_diag: &StateVector,
    decay: &StateVector,
    t_s: f64,
) -> (StateMatrix, StateMatrix) {
    // F without the Gauss-Markov diagonal: their decay enters through the scalings.
    let mut f0 = *f;
    for j in 0..STATES {
        if decay[j] > 0.0 {
            f0[(j, j)] = 0.0;
        }
    }
    let ft = f0 * t_s;
    let ft2 = ft * ft;
    let mut phi = ft2 * 0.5 + ft;
    for i in 0..STATES {
        phi[(i, i)] += 1.0;
    }
    // F Q: column j of F scaled by q_j.
    let mut fq = f0;
    for j in 0..STATES {
        let qj = q_diag[j];
        fq.column_mut(j).scale_mut(qj);
    }
    let mut qd = (fq + fq.transpose()) * (0.5 * t_s * t_s);
    for i in 0..STATES {
        qd[(i, i)] += q_diag[i] * t_s;
    }
    for j in 0..STATES {
        if !(decay[j] > 0.0) {
            continue;
        }
        let x = decay[j] * t_s;
        let k = DecayScaling::new(x);
        for i in 0..STATES {
            if i == j {
                continue;
            }
            // Column j of F₀ T is B T; of (F₀ T)² it is A B T² (F₀ has no sensor rows).
            phi[(i, j)] = ft[(i, j)] * k.g1 + ft2[(i, j)] * k.h;
            let cross = f0[(i, j)] * q_diag[j] * t_s * t_s * k.m;
            qd[(i, j)] = cross;
            qd[(j, i)] = cross;
        }
        phi[(j, j)] = k.d;
        qd[(j, j)] = q_diag[j] / (2.0 * decay[j]) * k.s;
    }
    (phi, qd)
}

/// A point to linearise the error dynamics at, in convention `C` (for [`continuous_model`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LinearizationPoint<C: LocalLevel> {
    /// Latitude \[rad\].
    pub lat_rad: f64,
    /// Height \[m\].
    pub height_m: f64,
    /// Velocity in `C`'s navigation axes \[m/s\].
    pub velocity: Vector<C::Nav>,
    /// Attitude `C_b^n`.
    pub attitude: Rotation<C::Body, C::Nav>,
    /// Angular rate `ω_ib^b` in `C`'s body axes \[rad/s\].
    pub angular_rate: Vector<C::Body>,
    /// Specific force `f^b` in `C`'s body axes \[m/s²\].
    pub specific_force: Vector<C::Body>,
}

/// The continuous error model `ẋ = F x + G w`, `E[w wᵀ] = diag(noise_psd) δ(t − τ)`, in the axes
/// of convention `C`: navigation blocks in `C`'s navigation axes, sensor blocks in its body axes
/// (the state order of [`super::StateBlock`]; noise order gyro, accelerometer, gyro bias,
/// accelerometer bias, gyro scale, accelerometer scale). The GNSS time offset has no dynamics
/// and no inertial noise here (its random walk, when configured, is a GNSS property the filter
/// adds to its own `Q`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ContinuousModel<C: LocalLevel> {
    /// `F` (25 × 25).
    pub f: StateMatrix,
    /// `G` (25 × 18).
    pub g: SMatrix<f64, STATES, NOISES>,
    /// The spectral densities of the noise inputs.
    pub noise_psd: SVector<f64, NOISES>,
    convention: PhantomData<C>,
}

/// The state transformation from ENU/RFU to convention `C`: `x_C = T x_ENU` (a signed
/// permutation; scale-factor blocks change axes without the sign).
pub(crate) fn state_transform<C: LocalLevel>() -> StateMatrix {
    let p = permutation::<C>();
    let mut t = StateMatrix::zeros();
    for block in StateBlock::ALL {
        if block.dimension() == 1 {
            t[(block.offset(), block.offset())] = 1.0;
            continue;
        }
        let m = if block.is_scale() { p.abs() } else { p };
        set(&mut t, block, block, &m);
    }
    t
}

/// The matrix of `C::vector_from_enu`.
fn permutation<C: LocalLevel>() -> Matrix3<f64> {
    Matrix3::from_columns(&[
        C::vector_from_enu(&Vector3::x()),
        C::vector_from_enu(&Vector3::y()),
        C::vector_from_enu(&Vector3::z()),
    ])
}

/// The error model at `point` (see [`ContinuousModel`]).
///
/// The error-state dynamics: continuous `F`, `G`, `Q` and their discretisation (docs/filter.md
/// §8.3).
///
/// In ENU navigation axes with RFU body axes, `R_M' = R_M + h`, `R_N' = R_N + h`, `C = C_b^n`,
/// sensor errors left in the corrected data `δω_ib^b = b_g + diag(ω_ib^b) s_g + w_g`,
/// `δf^b = b_a + diag(f^b) s_a + w_a`:
///
/// * `δṙ = F_rr δr + δv`, with `F_rr` rows `E: [v_U/R_N' − v_N tan L/R_M', v_E tan L/R_M', −v_E/R_N']`,
///   `N: [0, v_U/R_M', −v_N/R_M']`, `U: 0`;
/// * `δv̇ = [f^n×] φ − [(2ω_ie + ω_en)×] δv + [v×] (2δω_ie + δω_en) + δg + C δf^b`;
/// * `φ̇ = −[ω_in×] φ + δω_in − C δω_ib^b`;
/// * `ḃ = −b/τ + w_b` (Gauss-Markov) or `ḃ = 0` (random constant), the same for `s`; `δl̇ = 0`;
///
/// where `δω_ie = ∂ω_ie/∂r δr`, `δω_en = ∂ω_en/∂r δr + ∂ω_en/∂v δv`,
/// `δg = [0, 0, −∂γ/∂L δr_N/R_M' − ∂γ/∂h δh]` (the matrices, with the latitude derivatives of
/// the radii, are in `continuous_f_enu`). Noise `w = [w_g, w_a, w_bg, w_ba, w_sg, w_sa]`
/// enters through `G` with blocks `−C`, `C`, `I`, `I`, `I`, `I`; its spectral densities are
/// ARW², VRW² and `2σ²/τ`. Because ARW and VRW are the same on the three axes, `G Q Gᵀ` is
/// diagonal in any axes.
///
/// Discretisation over `T` with `F` held at its mean over the interval:
/// `Φ = I + F T + ½ (F T)²`, `Q_d = Q T + ½ T² (F Q + Q Fᵀ)` (the trapezoidal
/// `½ (Φ Q Φᵀ + Q) T` to second order), except that the Gauss-Markov states are discretised
/// exactly in their correlation time (`discretize`), so that any `τ > 0` is stable.
pub fn continuous_model<C: LocalLevel>(
    point: &LinearizationPoint<C>,
    earth: &Earth,
    imu: &ImuErrorModel,
    active: ActiveStates,
) -> ContinuousModel<C> {
    let v = C::vector_to_enu(point.velocity.raw());
    let q = C::quat_to_enu(point.attitude.quaternion());
    let c = q.to_rotation_matrix().into_inner();
    let w = C::vector_to_enu(point.angular_rate.raw());
    let fb = C::vector_to_enu(point.specific_force.raw());
    let inputs = ModelInputs {
        lat_rad: point.lat_rad,
        height_m: point.height_m,
        vel_enu: v,
        c_b_n: c,
        c_omega: c * Matrix3::from_diagonal(&w),
        c_force: c * Matrix3::from_diagonal(&fb),
        force_n: c * fb,
    };
    let f_enu = continuous_f_enu(&inputs, earth, imu, &active);
    let mut g = SMatrix::<f64, STATES, NOISES>::zeros();
    use StateBlock::*;
    let blocks: [(StateBlock, usize, Matrix3<f64>); 6] = [
        (Attitude, 0, -c),
        (Velocity, 3, c),
        (GyroBias, 6, Matrix3::identity()),
        (AccelBias, 9, Matrix3::identity()),
        (GyroScale, 12, Matrix3::identity()),
        (AccelScale, 15, Matrix3::identity()),
    ];
    for (block, col, m) in blocks {
        if active.contains(block) {
            g.fixed_view_mut::<3, 3>(block.offset(), col).copy_from(&m);
        }
    }
    let mut noise_psd = SVector::<f64, NOISES>::zeros();
    for (k, psd) in [
        imu.gyro_arw * imu.gyro_arw,
        imu.accel_vrw * imu.accel_vrw,
        imu.gyro_bias.driving_psd(),
        imu.accel_bias.driving_psd(),
        imu.gyro_scale.driving_psd(),
        imu.accel_scale.driving_psd(),
    ]
    .into_iter()
    .enumerate()
    {
        for i in 0..3 {
            noise_psd[3 * k + i] = psd;
        }
    }
    // To convention C: x_C = T x, w_C = U w (body-axis noises; scale drivers without sign).
    let t = state_transform::<C>();
    let p = permutation::<C>();
    let mut u = SMatrix::<f64, NOISES, NOISES>::zeros();
    for k in 0..6 {
        let m = if k >= 4 { p.abs() } else { p };
        u.fixed_view_mut::<3, 3>(3 * k, 3 * k).copy_from(&m);
    }
    ContinuousModel {
        f: t * f_enu * t.transpose(),
        g: t * g * u.transpose(),
        noise_psd,
        convention: PhantomData,
    }
}
