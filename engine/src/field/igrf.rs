//! The International Geomagnetic Reference Field, 14th generation
//! (IGRF-14; Alken et al., IAGA Working Group V-MOD, 2024,
//! doi:10.5281/zenodo.14012302): the main field from 1900 to 2025 and its
//! secular variation to 2030, in spherical harmonics of degree and order up
//! to 13. The coefficients are the published table (`data/IGRF14.shc`,
//! the SHC file as IAGA distributes it, byte for byte the one the ppigrf
//! package ships), compiled in.
//!
//! The potential, with a = 6371.2 km, and the Schmidt semi-normalised
//! associated Legendre functions P_n^m:
//!
//! `V = a sum_n (a/r)^(n+1) sum_m (g_n^m cos m phi + h_n^m sin m phi) P_n^m(cos theta)`,
//! `B = -grad V`.
//!
//! The coefficients at an epoch are interpolated linearly between the
//! five-yearly models, by the days between their 1 January (as ppigrf does;
//! after 2025 that is the secular variation, the 2030 column).

use crate::lanes::{Real, V3};
use crate::time::Epoch;

/// Why IGRF-14 cannot be had as asked.
#[derive(Clone, Debug, thiserror::Error, PartialEq)]
pub enum IgrfError {
    /// A degree outside 1 to [`MAX_DEGREE`].
    #[error("degree {0}: IGRF-14 has degrees 1 to {MAX_DEGREE}")]
    Degree(usize),
    /// An epoch outside the model's years.
    #[error("IGRF-14 covers {first:.0}-01-01 to {last:.0}-01-01")]
    Outside {
        /// Its first year.
        first: f64,
        /// Its last year.
        last: f64,
    },
}

/// The reference radius of the IGRF, metres.
pub const REFERENCE_RADIUS_M: f64 = 6_371.2e3;

/// The highest degree (and order) of IGRF-14.
pub const MAX_DEGREE: usize = 13;

/// The widest lanes an evaluation takes each lane's own coefficients for.
const MAX_LANES: usize = 16;

/// Coefficients (n, m) with n <= 13: the triangle's size.
const SIZE: usize = (MAX_DEGREE + 1) * (MAX_DEGREE + 2) / 2;

type Coefficients = [f64; SIZE];

static SHC: &str = include_str!("../../data/IGRF14.shc");

/// The index of (n, m) in a triangular array, n = 0..=N, m = 0..=n.
fn index(n: usize, m: usize) -> usize {
    n * (n + 1) / 2 + m
}

/// The IGRF-14 table: the epochs (years) and, per epoch, g and h.
struct Table {
    years: Vec<f64>,
    /// Per epoch: (g, h), each indexed by [`index`].
    models: Vec<(Coefficients, Coefficients)>,
}

fn table() -> &'static Table {
    static TABLE: std::sync::OnceLock<Table> = std::sync::OnceLock::new();
    TABLE.get_or_init(|| parse_shc(SHC).expect("the compiled-in IGRF-14 table parses"))
}

/// Parses an SHC file (comments, a header line, the epochs, then one line
/// per coefficient: n, m, a value per epoch; m < 0 is h_n^|m|).
fn parse_shc(text: &str) -> Result<Table, String> {
    let mut lines = text.lines().map(str::trim).filter(|l| !l.is_empty() && !l.starts_with('#'));
    let header: Vec<&str> = lines.next().ok_or("no header")?.split_whitespace().collect();
    let epochs: usize = header.get(2).ok_or("no epoch count")?.parse().map_err(|e| format!("{e}"))?;
    let years: Vec<f64> = lines
        .next()
        .ok_or("no epochs")?
        .split_whitespace()
        .map(|y| y.parse().map_err(|e| format!("epoch {y}: {e}")))
        .collect::<Result<_, _>>()?;
    if years.len() != epochs {
        return Err(format!("{} epochs, the header says {epochs}", years.len()));
    }
    let mut models = vec![([0.0; SIZE], [0.0; SIZE]); epochs];
    for line in lines {
        let v: Vec<&str> = line.split_whitespace().collect();
        let n: usize = v[0].parse().map_err(|e| format!("{line}: {e}"))?;
        let m: i64 = v[1].parse().map_err(|e| format!("{line}: {e}"))?;
        if n > MAX_DEGREE || m.unsigned_abs() as usize > n || v.len() != epochs + 2 {
            return Err(format!("{line}: not a coefficient line"));
        }
        for (k, model) in models.iter_mut().enumerate() {
            let x: f64 = v[k + 2].parse().map_err(|e| format!("{line}: {e}"))?;
            let slot = index(n, m.unsigned_abs() as usize);
            if m >= 0 { model.0[slot] = x } else { model.1[slot] = x }
        }
    }
    Ok(Table { years, models })
}

/// The first and last epoch of the model, as years (1900 and 2030).
pub fn valid_years() -> (f64, f64) {
    let t = table();
    (t.years[0], t.years[t.years.len() - 1])
}

/// The field model at one epoch, truncated at a degree: the coefficients
/// g_n^m, h_n^m (nT) and their rates (nT per second, the secular variation
/// at that epoch).
#[derive(Clone, Debug, PartialEq)]
pub struct Igrf {
    degree: usize,
    g: Coefficients,
    h: Coefficients,
    g_rate: Coefficients,
    h_rate: Coefficients,
}

/// The Earth-fixed point of (r, theta, phi) and its unit vectors r, theta, phi.
fn point_and_basis(r_m: f64, theta: f64, phi: f64) -> ([f64; 3], [[f64; 3]; 3]) {
    let (st, ct) = theta.sin_cos();
    let (sp, cp) = phi.sin_cos();
    let r_hat = [st * cp, st * sp, ct];
    (r_hat.map(|x| x * r_m), [r_hat, [ct * cp, ct * sp, -st], [-sp, cp, 0.0]])
}

/// `v`'s components along each of `basis`.
fn project(v: [f64; 3], basis: &[[f64; 3]; 3]) -> [f64; 3] {
    basis.map(|u| u[0] * v[0] + u[1] * v[1] + u[2] * v[2])
}

/// The model's last epoch, 1 January of its last year (2030): a run's
/// field after it is the model there, held.
pub fn end_epoch() -> Epoch {
    new_year(valid_years().1)
}

/// 1 January of `year` (a whole year of the table), 00:00 UTC.
fn new_year(year: f64) -> Epoch {
    Epoch::from_civil(year as i64, 1, 1, 0.0)
}

/// The seconds from 1 January of `year` to `epoch`.
fn seconds_from_new_year(year: f64, epoch: &Epoch) -> f64 {
    epoch.seconds_since_j2000 - new_year(year).seconds_since_j2000
}

impl Igrf {
    /// IGRF-14 at `epoch`, to degree `degree` (1 to 13). An epoch outside
    /// 1900-2030 or a degree out of range is an error naming it.
    pub fn at(epoch: &Epoch, degree: usize) -> Result<Self, IgrfError> {
        if !(1..=MAX_DEGREE).contains(&degree) {
            return Err(IgrfError::Degree(degree));
        }
        let t = table();
        let (first, last) = valid_years();
        if epoch < &new_year(first) || epoch > &new_year(last) {
            return Err(IgrfError::Outside { first, last });
        }
        let k = t.years.iter().rposition(|y| seconds_from_new_year(*y, epoch) >= 0.0).unwrap_or(0);
        let k = k.min(t.years.len() - 2);
        let span = seconds_from_new_year(t.years[k], &new_year(t.years[k + 1]));
        let w = seconds_from_new_year(t.years[k], epoch) / span;
        let (a, b) = (&t.models[k], &t.models[k + 1]);
        let size = index(degree, degree) + 1;
        let mix = |x: &Coefficients, y: &Coefficients| -> Coefficients {
            std::array::from_fn(|i| if i < size { x[i] + w * (y[i] - x[i]) } else { 0.0 })
        };
        let rate = |x: &Coefficients, y: &Coefficients| -> Coefficients {
            std::array::from_fn(|i| if i < size { (y[i] - x[i]) / span } else { 0.0 })
        };
        Ok(Igrf {
            degree,
            g: mix(&a.0, &b.0),
            h: mix(&a.1, &b.1),
            g_rate: rate(&a.0, &b.0),
            h_rate: rate(&a.1, &b.1),
        })
    }

    /// The degree it is truncated at.
    pub fn degree(&self) -> usize {
        self.degree
    }

    /// g_n^m (nT) at the epoch.
    pub fn g(&self, n: usize, m: usize) -> f64 {
        self.g[index(n, m)]
    }

    /// h_n^m (nT) at the epoch.
    pub fn h(&self, n: usize, m: usize) -> f64 {
        self.h[index(n, m)]
    }

    /// The one evaluation, over lanes (f64 is one lane): at the Earth-fixed
    /// position `r` (m), with the coefficients `dt` seconds on along their
    /// rates, the field (nT), its gradient `[i][j] = dB_i/dx_j` (nT/m, when
    /// `gradient`) and its secular variation (nT/s, when `rate`), in
    /// Earth-fixed axes. The angles come as ratios of the coordinates (no
    /// trigonometry); the Legendre functions by precomputed recursions,
    /// cos(m phi) and sin(m phi) by their own, and P_n^m's second
    /// derivative from Legendre's equation; the gradient from the spherical
    /// components' derivatives and those of their basis vectors. Plain
    /// arithmetic only, so every lane is the scalar evaluation's bits.
    #[inline(always)]
    pub(crate) fn earth_fixed_lanes<R: Real>(
        &self,
        dt: R,
        r: V3<R>,
        gradient: bool,
        rate: bool,
    ) -> (V3<R>, [[R; 3]; 3], V3<R>) {
        earth_fixed_with(self.degree, self, dt, r, gradient, rate)
    }

    /// The field (B_r, B_theta, B_phi), nT, at radius `r_m` (metres),
    /// geocentric colatitude `theta` and east longitude `phi` (radians).
    pub fn spherical(&self, r_m: f64, theta: f64, phi: f64) -> [f64; 3] {
        let (r, basis) = point_and_basis(r_m, theta, phi);
        project(self.earth_fixed_all(0.0, r, false, false).0, &basis)
    }

    /// The field's secular variation at a fixed point, (dB_r, dB_theta,
    /// dB_phi)/dt in nT/s.
    pub fn spherical_rate(&self, r_m: f64, theta: f64, phi: f64) -> [f64; 3] {
        let (r, basis) = point_and_basis(r_m, theta, phi);
        project(self.earth_fixed_all(0.0, r, false, true).2, &basis)
    }

    /// The field in Earth-fixed Cartesian axes (x to longitude 0 on the
    /// equator, z to the north pole), nT, at the Earth-fixed position `r`
    /// (metres).
    pub fn earth_fixed(&self, r: [f64; 3]) -> [f64; 3] {
        self.earth_fixed_all(0.0, r, false, false).0
    }

    /// The gradient of the Earth-fixed field at `r` (metres):
    /// `d[i][j] = dB_i/dx_j`, nT/m, analytic: the derivatives of the
    /// spherical components and of their basis vectors.
    pub fn earth_fixed_gradient(&self, r: [f64; 3]) -> [[f64; 3]; 3] {
        self.earth_fixed_all(0.0, r, true, false).1
    }

    /// In one pass, at the Earth-fixed `r` with the coefficients `dt`
    /// seconds on: the field (nT), its gradient (nT/m, when `gradient`) and
    /// its secular variation (nT/s, when `rate`), in Earth-fixed axes.
    pub fn earth_fixed_all(
        &self,
        dt: f64,
        r: [f64; 3],
        gradient: bool,
        rate: bool,
    ) -> ([f64; 3], [[f64; 3]; 3], [f64; 3]) {
        let (b, g, sv) = self.earth_fixed_lanes::<f64>(dt, V3::new(r[0], r[1], r[2]), gradient, rate);
        ([b.x, b.y, b.z], g, [sv.x, sv.y, sv.z])
    }
}

/// Where the evaluation takes each coefficient (n, m) at index `i`, lane by
/// lane: g, h (nT) and their rates (nT/s).
pub(crate) trait CoefficientLanes<R: Real> {
    fn at(&self, i: usize) -> (R, R, R, R);
}

impl<R: Real> CoefficientLanes<R> for Igrf {
    /// One model for every lane.
    #[inline(always)]
    fn at(&self, i: usize) -> (R, R, R, R) {
        (R::splat(self.g[i]), R::splat(self.h[i]), R::splat(self.g_rate[i]), R::splat(self.h_rate[i]))
    }
}

/// Each lane's own model: the coefficients of the interval its time lies
/// in, read lane by lane as the evaluation asks for them.
pub(crate) struct PerLane<'a> {
    models: [&'a Igrf; MAX_LANES],
}

impl<'a> PerLane<'a> {
    /// Lane `i` from `models[i]`.
    fn new(models: [&'a Igrf; MAX_LANES]) -> Self {
        PerLane { models }
    }

    /// One coefficient of every lane's model, side by side.
    #[inline(always)]
    fn lanes<R: Real>(&self, get: impl Fn(&Igrf) -> f64) -> R {
        let mut values = [0.0; MAX_LANES];
        for (v, m) in values.iter_mut().zip(&self.models).take(R::LANES) {
            *v = get(m);
        }
        R::load(&values)
    }
}

impl<R: Real> CoefficientLanes<R> for PerLane<'_> {
    #[inline(always)]
    fn at(&self, i: usize) -> (R, R, R, R) {
        (
            self.lanes(|m| m.g[i]),
            self.lanes(|m| m.h[i]),
            self.lanes(|m| m.g_rate[i]),
            self.lanes(|m| m.h_rate[i]),
        )
    }
}

/// The one evaluation, over lanes, with the coefficients of degree
/// `n_max` from `coefficients` moved `dt` seconds on along their rates:
/// see [`Igrf::earth_fixed_lanes`]. Plain arithmetic only, so every lane is
/// the scalar evaluation's bits, wherever its coefficients come from.
#[inline(always)]
#[allow(clippy::needless_range_loop)]
fn earth_fixed_with<R: Real, C: CoefficientLanes<R>>(
    n_max: usize,
    coefficients: &C,
    dt: R,
    r: V3<R>,
    gradient: bool,
    rate: bool,
) -> (V3<R>, [[R; 3]; 3], V3<R>) {
    let rec = recursion();

    let zero = R::splat(0.0);
    let rho = (r.x * r.x + r.y * r.y).sqrt();
    let radius = (rho * rho + r.z * r.z).sqrt();
    // The longitude's cosine and sine from the true distance to the axis
    // (longitude 0 on it); sin(theta) kept off zero by a hair: at a pole
    // the sin(theta) of B_phi's denominator is also in every P_n^m with
    // m > 0, and the limit holds.
    let on_axis = rho.le_bits(zero);
    let rho_phi = rho.one_where_not_positive();
    let (sp, cp) = (r.y / rho_phi, R::blend(on_axis, r.x / rho_phi, R::splat(1.0)));
    let (s, c) = (rho.max(R::splat(1e-12) * radius) / radius, r.z / radius);
    let mut cos_m = [zero; MAX_DEGREE + 1];
    let mut sin_m = [zero; MAX_DEGREE + 1];
    cos_m[0] = R::splat(1.0);
    for m in 1..=n_max {
        cos_m[m] = cos_m[m - 1] * cp - sin_m[m - 1] * sp;
        sin_m[m] = sin_m[m - 1] * cp + cos_m[m - 1] * sp;
    }
    // The Schmidt functions and their theta-derivatives, degree by degree:
    // only the last two degrees are kept (the recursion needs no more), and
    // each degree is summed as soon as it is made. The same values and the
    // same order of sums as keeping the whole triangle, in a fraction of
    // the memory (zeroing the triangle was 8% of a campaign's time).
    let mut p = [[zero; MAX_DEGREE + 1]; 3];
    let mut dp = [[zero; MAX_DEGREE + 1]; 3];
    p[0][0] = R::splat(1.0);
    let ratio = R::splat(REFERENCE_RADIUS_M) / radius;
    let mut power = ratio * ratio;
    let (mut b, mut d, mut sv) = ([zero; 3], [[zero; 3]; 3], [zero; 3]);
    let inv_s = R::splat(1.0) / s;
    for n in 1..=n_max {
        // Degree n from n - 1 (row (n - 1) % 3) and n - 2 (row (n - 2) % 3).
        let (cur, prev, prev2) = (n % 3, (n - 1) % 3, (n + 1) % 3);
        for m in 0..n {
            let i = index(n, m);
            let (a, b) = (R::splat(rec.a[i]), R::splat(rec.b[i]));
            let (pk, dpk) = if m + 2 <= n { (p[prev2][m], dp[prev2][m]) } else { (zero, zero) };
            p[cur][m] = a * c * p[prev][m] - b * pk;
            dp[cur][m] = a * (c * dp[prev][m] - s * p[prev][m]) - b * dpk;
        }
        let dg = R::splat(rec.diag[n]);
        p[cur][n] = dg * s * p[prev][n - 1];
        dp[cur][n] = dg * (s * dp[prev][n - 1] + c * p[prev][n - 1]);
        let (p, dp) = (&p[cur], &dp[cur]);
        power = power * ratio; // (a/r)^(n+2)
        let nf = R::splat(n as f64);
        let n1 = R::splat((n + 1) as f64);
        let k = R::splat((n + 2) as f64) / radius;
        for m in 0..=n {
            let i = index(n, m);
            let mf = R::splat(m as f64);
            let (g0, h0, gr, hr) = coefficients.at(i);
            let g = g0 + gr * dt;
            let h = h0 + hr * dt;
            let sv0 = g * cos_m[m] + h * sin_m[m]; // S
            let sv1 = mf * (h * cos_m[m] - g * sin_m[m]); // dS/dphi
            let a = power;
            b[0] = b[0] + n1 * a * sv0 * p[m];
            b[1] = b[1] - a * sv0 * dp[m];
            b[2] = b[2] - a * sv1 * p[m] * inv_s;
            if gradient {
                let d2p = -(c * inv_s) * dp[m] - (nf * n1 - mf * mf * inv_s * inv_s) * p[m];
                d[0][0] = d[0][0] - k * n1 * a * sv0 * p[m];
                d[0][1] = d[0][1] + n1 * a * sv0 * dp[m];
                d[0][2] = d[0][2] + n1 * a * sv1 * p[m];
                d[1][0] = d[1][0] + k * a * sv0 * dp[m];
                d[1][1] = d[1][1] - a * sv0 * d2p;
                d[1][2] = d[1][2] - a * sv1 * dp[m];
                d[2][0] = d[2][0] + k * a * sv1 * p[m] * inv_s;
                d[2][1] = d[2][1] - a * sv1 * (dp[m] * s - p[m] * c) * inv_s * inv_s;
                d[2][2] = d[2][2] + a * mf * mf * sv0 * p[m] * inv_s;
            }
            if rate {
                let s_rate = gr * cos_m[m] + hr * sin_m[m];
                let s1_rate = mf * (hr * cos_m[m] - gr * sin_m[m]);
                sv[0] = sv[0] + n1 * a * s_rate * p[m];
                sv[1] = sv[1] - a * s_rate * dp[m];
                sv[2] = sv[2] - a * s1_rate * p[m] * inv_s;
            }
        }
    }
    let r_hat = V3::new(s * cp, s * sp, c);
    let t_hat = V3::new(c * cp, c * sp, -s);
    let p_hat = V3::new(-sp, cp, zero);
    // No closures and no `array::from_fn` over lanes here or below: they
    // need not be inlined into the caller's SIMD target features, and out
    // of line every lane operation is a call (IGRF-14's lanes ran slower
    // than one lane at a time because of it).
    let field = cartesian(r_hat, t_hat, p_hat, b);
    let secular = if rate { cartesian(r_hat, t_hat, p_hat, sv) } else { V3::new(zero, zero, zero) };
    if !gradient {
        return (field, [[zero; 3]; 3], secular);
    }
    let [br, bt, bp] = b;
    // dB/dq as Cartesian vectors, with the basis vectors' derivatives:
    // dr/dtheta = t, dr/dphi = sin(theta) p, dt/dtheta = -r,
    // dt/dphi = cos(theta) p, dp/dphi = -(sin(theta) r + cos(theta) t).
    let db_dr = cartesian(r_hat, t_hat, p_hat, [d[0][0], d[1][0], d[2][0]]);
    let db_dt = cartesian(r_hat, t_hat, p_hat, [d[0][1] - bt, d[1][1] + br, d[2][1]]);
    let db_dp =
        cartesian(r_hat, t_hat, p_hat, [d[0][2] - bp * s, d[1][2] - bp * c, d[2][2] + br * s + bt * c]);
    // grad q: grad r = r, grad theta = t / r, grad phi = p / (r sin theta).
    let (gt, gp) = (t_hat.scale(R::splat(1.0) / radius), p_hat.scale(R::splat(1.0) / (radius * s)));
    let (dr, dtt, dpp) =
        ([db_dr.x, db_dr.y, db_dr.z], [db_dt.x, db_dt.y, db_dt.z], [db_dp.x, db_dp.y, db_dp.z]);
    let (rh, gth, gph) = ([r_hat.x, r_hat.y, r_hat.z], [gt.x, gt.y, gt.z], [gp.x, gp.y, gp.z]);
    let mut g = [[zero; 3]; 3];
    for i in 0..3 {
        for j in 0..3 {
            g[i][j] = dr[i] * rh[j] + dtt[i] * gth[j] + dpp[i] * gph[j];
        }
    }
    (field, g, secular)
}

/// `v`'s spherical components (r, theta, phi) as a Cartesian vector.
#[inline(always)]
fn cartesian<R: Real>(r_hat: V3<R>, t_hat: V3<R>, p_hat: V3<R>, v: [R; 3]) -> V3<R> {
    r_hat.scale(v[0]).plus(t_hat.scale(v[1])).plus(p_hat.scale(v[2]))
}

/// The recursion constants of the Schmidt functions: for m < n,
/// `P_n^m = a (cos theta) P_(n-1)^m - b P_(n-2)^m` with
/// `a = (2n - 1)/sqrt(n^2 - m^2)`, `b = sqrt((n-1)^2 - m^2)/sqrt(n^2 - m^2)`;
/// on the diagonal `P_n^n = diag_n sin(theta) P_(n-1)^(n-1)` with
/// `diag_1 = 1`, `diag_n = sqrt((2n - 1)/(2n))`.
struct Recursion {
    a: Coefficients,
    b: Coefficients,
    diag: [f64; MAX_DEGREE + 1],
}

fn recursion() -> &'static Recursion {
    static R: std::sync::OnceLock<Recursion> = std::sync::OnceLock::new();
    R.get_or_init(|| {
        let (mut a, mut b, mut diag) = ([0.0; SIZE], [0.0; SIZE], [0.0; MAX_DEGREE + 1]);
        for n in 1..=MAX_DEGREE {
            diag[n] = if n == 1 { 1.0 } else { ((2 * n - 1) as f64 / (2 * n) as f64).sqrt() };
            for m in 0..n {
                let norm = ((n * n - m * m) as f64).sqrt();
                a[index(n, m)] = (2 * n - 1) as f64 / norm;
                let below = ((n - 1) * (n - 1)) as f64 - (m * m) as f64;
                b[index(n, m)] = below.max(0.0).sqrt() / norm;
            }
        }
        Recursion { a, b, diag }
    })
}

/// IGRF-14 as the engine samples it along a run: the model from the run's
/// epoch on (t = 0 there), the Earth turning under the inertial axes from
/// its rotation angle at the epoch, at the engine's omega_E.
///
/// The coefficients follow IGRF-14 with time (linear within each five-year
/// interval, the secular variation after 2025) and stay at their 2030
/// values after 2030, where the model ends.
#[derive(Clone, Debug, PartialEq)]
pub struct IgrfField {
    /// The model at the start of each interval the run crosses (seconds
    /// from the epoch; the first at 0), with that interval's rates; the
    /// last one starts at 2030 with no rate.
    intervals: Vec<(f64, Igrf)>,
    /// The Earth rotation angle at t = 0, rad.
    theta0: f64,
}

impl IgrfField {
    /// IGRF-14 of degree `degree` from the UTC `epoch` on.
    pub fn new(epoch: &Epoch, degree: usize) -> Result<Self, IgrfError> {
        let first = Igrf::at(epoch, degree)?;
        let mut intervals = vec![(0.0, first)];
        let last = valid_years().1;
        for year in table().years.iter().copied() {
            let start = new_year(year);
            let t = -seconds_from_new_year(year, epoch);
            if t > 0.0 {
                let mut model = Igrf::at(&start, degree)?;
                if year == last {
                    model.g_rate = [0.0; SIZE];
                    model.h_rate = [0.0; SIZE];
                }
                intervals.push((t, model));
            }
        }
        Ok(IgrfField { intervals, theta0: epoch.earth_rotation_angle() })
    }

    /// The degree.
    pub fn degree(&self) -> usize {
        self.intervals[0].1.degree
    }

    /// The model of the interval holding `t` (seconds from the epoch) and
    /// the seconds into it.
    #[cfg(test)]
    fn interval_at(&self, t: f64) -> (&Igrf, f64) {
        let (start, base) = &self.intervals[self.interval_index(t)];
        (base, t - start)
    }

    /// The model at `t` seconds from the epoch (its coefficients moved on
    /// along their rates).
    #[cfg(test)]
    fn model_at(&self, t: f64) -> Igrf {
        let (base, dt) = self.interval_at(t);
        let mut m = base.clone();
        for i in 0..SIZE {
            m.g[i] += m.g_rate[i] * dt;
            m.h[i] += m.h_rate[i] * dt;
        }
        m
    }

    /// The field `B` (T) and, when `with_rate`, its rate `dB/dt` (T/s)
    /// along the trajectory, in inertial axes, at `t` seconds from the
    /// epoch, inertial position `r` (m) and velocity `v` (m/s):
    /// `B = Rz(theta) B_E(Rz(-theta) r)` with theta the Earth's rotation
    /// angle, and `dB/dt = omega_E Z x B + Rz(theta) [grad B_E v_E + dB_E/dt]`
    /// with `v_E = Rz(-theta) (v - omega_E Z x r)`, the velocity over the
    /// turning Earth, and `dB_E/dt` the secular variation.
    pub fn sample(&self, t: f64, r: [f64; 3], v: [f64; 3], with_rate: bool) -> ([f64; 3], [f64; 3]) {
        let (b, rate) =
            self.sample_lanes::<f64>(t, V3::new(r[0], r[1], r[2]), V3::new(v[0], v[1], v[2]), with_rate);
        ([b.x, b.y, b.z], [rate.x, rate.y, rate.z])
    }

    /// [`IgrfField::sample`] over lanes, each lane the scalar bits. Lanes
    /// in one five-year interval (nearly always, in a short campaign) share
    /// one model; otherwise each lane takes its own interval's coefficients
    /// and the evaluation stays in the lanes (the same arithmetic, lane by
    /// lane, as the scalar path).
    #[inline(always)]
    pub(crate) fn sample_lanes<R: Real>(&self, t: R, r: V3<R>, v: V3<R>, with_rate: bool) -> (V3<R>, V3<R>) {
        let k = self.interval_index(t.lane(0));
        let degree = self.degree();
        let w = R::splat(crate::constants::EARTH_ROTATION_RAD_S);
        let (s, c) = crate::trig::sin_cos(R::splat(self.theta0) + w * t);
        let (be, g, sv) = if R::LANES > 1 && (1..R::LANES).any(|i| self.interval_index(t.lane(i)) != k) {
            let mut start = R::splat(0.0);
            let mut models: [&Igrf; MAX_LANES] = [&self.intervals[k].1; MAX_LANES];
            for (i, model) in models.iter_mut().enumerate().take(R::LANES) {
                let (s_i, m_i) = &self.intervals[self.interval_index(t.lane(i))];
                start.set_lane(i, *s_i);
                *model = m_i;
            }
            earth_fixed_with(
                degree,
                &PerLane::new(models),
                t - start,
                to_earth(r, s, c),
                with_rate,
                with_rate,
            )
        } else {
            let (start, model) = &self.intervals[k];
            model.earth_fixed_lanes(t - R::splat(*start), to_earth(r, s, c), with_rate, with_rate)
        };
        let nano = R::splat(1e-9);
        let b = to_inertial(be, s, c).scale(nano);
        if !with_rate {
            return (b, V3::new(R::splat(0.0), R::splat(0.0), R::splat(0.0)));
        }
        // The velocity over the turning Earth, in Earth-fixed axes.
        let ve = to_earth(V3::new(v.x + w * r.y, v.y - w * r.x, v.z), s, c);
        let local = V3::new(
            g[0][0] * ve.x + g[0][1] * ve.y + g[0][2] * ve.z + sv.x,
            g[1][0] * ve.x + g[1][1] * ve.y + g[1][2] * ve.z + sv.y,
            g[2][0] * ve.x + g[2][1] * ve.y + g[2][2] * ve.z + sv.z,
        );
        let turned = to_inertial(local, s, c).scale(nano);
        let rate = V3::new(turned.x - w * b.y, turned.y + w * b.x, turned.z);
        (b, rate)
    }

    /// The interval holding `t` (seconds from the epoch).
    pub(crate) fn interval_index(&self, t: f64) -> usize {
        self.intervals.iter().rposition(|(start, _)| *start <= t).unwrap_or(0)
    }

    /// Interval `i`: its start (seconds from the epoch), the next one's
    /// (infinite for the last), and its model (coefficients at its start,
    /// with their rates).
    pub(crate) fn interval(&self, i: usize) -> (f64, f64, &Igrf) {
        let end = self.intervals.get(i + 1).map_or(f64::INFINITY, |(start, _)| *start);
        (self.intervals[i].0, end, &self.intervals[i].1)
    }

    /// The Earth rotation angle at t = 0, rad.
    pub(crate) fn rotation_angle0(&self) -> f64 {
        self.theta0
    }
}

/// `x` in Earth-fixed axes from inertial ones, the Earth turned by an
/// angle of sine `s` and cosine `c`: `Rz(-angle) x`. (Functions, not
/// closures: a closure is compiled without the SIMD target features, so
/// every lane operation in it would be a call.)
#[inline(always)]
pub(crate) fn to_earth<R: Real>(x: V3<R>, s: R, c: R) -> V3<R> {
    V3::new(c * x.x + s * x.y, c * x.y - s * x.x, x.z)
}

/// `x` in inertial axes from Earth-fixed ones: `Rz(angle) x`.
#[inline(always)]
pub(crate) fn to_inertial<R: Real>(x: V3<R>, s: R, c: R) -> V3<R> {
    V3::new(c * x.x - s * x.y, s * x.x + c * x.y, x.z)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::constants::DIPOLE_CONSTANT;

    fn epoch(s: &str) -> Epoch {
        Epoch::parse(s).unwrap()
    }

    #[test]
    fn the_table_is_the_published_one() {
        let t = table();
        assert_eq!(t.years.len(), 27);
        assert_eq!((t.years[0], t.years[26]), (1900.0, 2030.0));
        // Spot checks against the published table: g_1^0, g_1^1, h_1^1 in
        // 2025, and the last line (h_13^13 in 2030).
        let m2025 = &t.models[25];
        assert_eq!(
            (m2025.0[index(1, 0)], m2025.0[index(1, 1)], m2025.1[index(1, 1)]),
            (-29350.0, -1410.3, 4545.5)
        );
        assert_eq!(t.models[26].1[index(13, 13)], -0.5);
        // At an epoch of the table, its coefficients exactly.
        let igrf = Igrf::at(&epoch("2020-01-01"), 13).unwrap();
        assert_eq!((igrf.g(1, 0), igrf.h(13, 13)), (-29403.41, t.models[24].1[index(13, 13)]));
    }

    #[test]
    fn epochs_and_degrees_out_of_range_are_refused() {
        assert!(
            Igrf::at(&epoch("1899-12-31"), 13).unwrap_err().to_string().contains("1900-01-01 to 2030-01-01")
        );
        assert!(Igrf::at(&epoch("2030-01-02"), 13).is_err());
        assert_eq!(Igrf::at(&epoch("2013-06-01"), 14).unwrap_err(), IgrfError::Degree(14));
        assert!(Igrf::at(&epoch("2013-06-01"), 14).unwrap_err().to_string().contains("degrees 1 to 13"));
        assert!(Igrf::at(&epoch("2013-06-01"), 0).is_err());
    }

    /// ppigrf 2.1.0 (`igrf_gc`, the same coefficients) at points over the
    /// globe and 300-1500 km: (date, r km, colatitude deg, east longitude
    /// deg, B_r, B_theta, B_phi nT).
    const PPIGRF: &[(&str, f64, f64, f64, [f64; 3])] = &include!("../../tests/data/ppigrf_values.in");

    #[test]
    fn the_field_matches_ppigrf_over_the_globe() {
        for (date, r_km, colat, lon, expected) in PPIGRF {
            let igrf = Igrf::at(&epoch(date), 13).unwrap();
            let b = igrf.spherical(r_km * 1e3, colat.to_radians(), lon.to_radians());
            for k in 0..3 {
                assert!(
                    (b[k] - expected[k]).abs() < 1e-6,
                    "{date} r {r_km} colat {colat} lon {lon}: component {k}: {} vs {}",
                    b[k],
                    expected[k]
                );
            }
        }
    }

    #[test]
    fn degree_one_is_the_tilted_dipole_of_its_coefficients() {
        // B = 3 R (m . R)/|R|^5 - m/|R|^3 with m = a^3 (g11, h11, g10): the
        // potential of degree 1 is a^3 m . R / |R|^3.
        let igrf = Igrf::at(&epoch("2013-06-01"), 1).unwrap();
        let a = REFERENCE_RADIUS_M;
        let m = [igrf.g(1, 1), igrf.h(1, 1), igrf.g(1, 0)].map(|x| x * a * a * a);
        for r in [[7.1e6, 0.0, 0.0], [1.0e6, -4.0e6, 5.9e6], [-3.0e6, 2.0e6, -6.5e6]] {
            let b = igrf.earth_fixed(r);
            let rr = (r[0] * r[0] + r[1] * r[1] + r[2] * r[2]).sqrt();
            let mr = m[0] * r[0] + m[1] * r[1] + m[2] * r[2];
            for k in 0..3 {
                let dipole = 3.0 * r[k] * mr / rr.powi(5) - m[k] / rr.powi(3);
                assert!((b[k] - dipole).abs() < 1e-9 * 3e4, "{k}: {} vs {dipole}", b[k]);
            }
        }
        // Its strength against the engine's dipole, C = mu0 mu_E / 4 pi with
        // the paper's mu_E = 7.94e22 A m^2: the 2013 dipole is 2.7% weaker
        // (a^3 |g1| = 7.73e15 T m^3, mu_E = 7.69e22 A m^2).
        let g1 = (igrf.g(1, 0).powi(2) + igrf.g(1, 1).powi(2) + igrf.h(1, 1).powi(2)).sqrt();
        let c = g1 * 1e-9 * a.powi(3);
        assert!((c / DIPOLE_CONSTANT - 0.973).abs() < 0.002, "{c} vs {DIPOLE_CONSTANT}");
    }

    #[test]
    fn the_gradient_is_the_fields_derivative() {
        let igrf = Igrf::at(&epoch("2013-06-01"), 13).unwrap();
        for r in [[3.2e6, -4.1e6, 4.9e6], [7.1e6, 1.0, 0.0], [-1.0e6, 2.0e6, -6.6e6], [1.0e5, -2.0e5, 7.0e6]]
        {
            let d = igrf.earth_fixed_gradient(r);
            let scale = d.iter().flatten().fold(0.0f64, |a, x| a.max(x.abs()));
            // Against central differences of the field over 10 m.
            for j in 0..3 {
                let (mut up, mut down) = (r, r);
                up[j] += 10.0;
                down[j] -= 10.0;
                let (bu, bd) = (igrf.earth_fixed(up), igrf.earth_fixed(down));
                for i in 0..3 {
                    let fd = (bu[i] - bd[i]) / 20.0;
                    assert!((d[i][j] - fd).abs() < 1e-7 * scale, "{r:?} d{i}/d{j}: {} vs {fd}", d[i][j]);
                }
            }
            // No divergence and no curl outside the sources.
            assert!((d[0][0] + d[1][1] + d[2][2]).abs() < 1e-9 * scale, "divergence at {r:?}");
            for (i, j) in [(0, 1), (0, 2), (1, 2)] {
                assert!((d[i][j] - d[j][i]).abs() < 1e-9 * scale, "curl {i}{j} at {r:?}");
            }
        }
    }

    #[test]
    fn the_rate_along_an_orbit_is_the_change_of_the_field_seen_there() {
        // A circular orbit at 770 km, 72.5 deg from the equator.
        let field = IgrfField::new(&epoch("2013-06-01T00:00:00Z"), 13).unwrap();
        let radius = REFERENCE_RADIUS_M + 770e3;
        let n = (crate::constants::MU_EARTH / radius.powi(3)).sqrt();
        let (si, ci) = 72.5f64.to_radians().sin_cos();
        let at = |t: f64| {
            let (s, c) = (n * t).sin_cos();
            (
                [radius * c, radius * s * ci, radius * s * si],
                [-radius * n * s, radius * n * c * ci, radius * n * c * si],
            )
        };
        for t in [0.0, 1234.5, 86_400.0 * 200.0] {
            let (r, v) = at(t);
            let (_, rate) = field.sample(t, r, v, true);
            let h = 0.5;
            let ((rp, vp), (rm, vm)) = (at(t + h), at(t - h));
            let (bp, _) = field.sample(t + h, rp, vp, false);
            let (bm, _) = field.sample(t - h, rm, vm, false);
            let scale = rate.iter().fold(0.0f64, |a, x| a.max(x.abs()));
            for k in 0..3 {
                let fd = (bp[k] - bm[k]) / (2.0 * h);
                assert!((rate[k] - fd).abs() < 1e-6 * scale, "t {t}, {k}: {} vs {fd}", rate[k]);
            }
        }
    }

    #[test]
    fn at_a_pole_the_field_is_its_limit() {
        let igrf = Igrf::at(&epoch("2013-06-01"), 13).unwrap();
        for z in [7.0e6, -7.0e6] {
            let at = igrf.earth_fixed([0.0, 0.0, z]);
            let near = igrf.earth_fixed([0.01, 0.0, z]);
            for k in 0..3 {
                assert!((at[k] - near[k]).abs() < 1e-6 * 6e4, "{z}: {k}: {} vs {}", at[k], near[k]);
            }
        }
    }

    #[test]
    fn lanes_give_each_runs_scalar_bits_within_and_across_intervals() {
        use crate::lanes::Lanes;
        let field = IgrfField::new(&epoch("2014-12-31T23:00:00Z"), 13).unwrap();
        let r = |k: f64| [7.1e6 * (0.3 * k).cos(), 7.1e6 * (0.3 * k).sin() * 0.2, 6.9e6 * (0.3 * k).sin()];
        let v = |k: f64| [-7.0e3 * (0.3 * k).sin(), 1.4e3, 7.2e3 * (0.3 * k).cos()];
        // Within one interval, and with one lane past 2015-01-01.
        for times in [[10.0, 200.0, 1000.0, 3000.0], [10.0, 200.0, 4000.0, 9000.0]] {
            let lanes = |f: &dyn Fn(usize) -> [f64; 3]| {
                let (mut x, mut y, mut z) = ([0.0; 4], [0.0; 4], [0.0; 4]);
                for i in 0..4 {
                    [x[i], y[i], z[i]] = f(i);
                }
                V3::new(Lanes(x), Lanes(y), Lanes(z))
            };
            let (b, rate) =
                field.sample_lanes(Lanes(times), lanes(&|i| r(i as f64)), lanes(&|i| v(i as f64)), true);
            for i in 0..4 {
                let (bs, rs) = field.sample(times[i], r(i as f64), v(i as f64), true);
                assert_eq!(b.lane(i).map(f64::to_bits), bs.map(f64::to_bits), "lane {i} at {times:?}");
                assert_eq!(rate.lane(i).map(f64::to_bits), rs.map(f64::to_bits), "lane {i} at {times:?}");
            }
        }
    }

    #[test]
    fn the_field_evolves_with_the_secular_variation_and_stops_in_2030() {
        let start = epoch("2013-06-01T00:00:00Z");
        let field = IgrfField::new(&start, 13).unwrap();
        // A year on (the same interval), the model of that date.
        let year = 365.0 * 86_400.0;
        let later = field.model_at(year);
        let direct = Igrf::at(&start.plus_seconds(year), 13).unwrap();
        for (a, b) in later.g.iter().zip(&direct.g) {
            assert!((a - b).abs() < 1e-9 * a.abs().max(1.0), "{a} vs {b}");
        }
        // Past 2030, the 2030 model, frozen.
        let end = Igrf::at(&epoch("2030-01-01"), 13).unwrap();
        let t_end = epoch("2030-01-01").seconds_since_j2000 - start.seconds_since_j2000;
        for t in [t_end + 1.0, t_end + 10.0 * year] {
            assert_eq!(field.model_at(t).g, end.g);
        }
    }

    #[test]
    fn the_secular_variation_is_the_fields_change_in_time() {
        let igrf = Igrf::at(&epoch("2013-06-01"), 13).unwrap();
        let later = Igrf::at(&epoch("2013-06-01T00:00:00Z").plus_seconds(86_400.0 * 30.0), 13).unwrap();
        let (r, th, ph) = (7.136e6, 1.1, -0.4);
        let rate = igrf.spherical_rate(r, th, ph);
        let (b0, b1) = (igrf.spherical(r, th, ph), later.spherical(r, th, ph));
        for k in 0..3 {
            let fd = (b1[k] - b0[k]) / (86_400.0 * 30.0);
            assert!((rate[k] - fd).abs() < 1e-9 * rate[k].abs().max(1e-9), "{k}: {} vs {fd}", rate[k]);
        }
    }
}
