//! Published reference values the model is validated against (tests and
//! `sttw validate` both read them from here).

/// Meijaard et al. (2007), eq. (A 12)–(A 14) and §4: the benchmark bicycle's
/// linearised coefficient matrices, rows/columns [roll, steer].
pub const BENCHMARK_M: [[f64; 2]; 2] = [[80.81722, 2.31941332208709], [2.31941332208709, 0.29784188199686]];
pub const BENCHMARK_C1: [[f64; 2]; 2] = [[0.0, 33.86641391492494], [-0.85035641456978, 1.68540397397560]];
pub const BENCHMARK_K0: [[f64; 2]; 2] = [[-80.95, -2.59951685249872], [-2.59951685249872, -0.80329488458618]];
pub const BENCHMARK_K2: [[f64; 2]; 2] = [[0.0, 76.59734589573222], [0.0, 2.65431523794604]];
/// Weave and capsize speeds of the benchmark bicycle, m/s.
pub const BENCHMARK_WEAVE_SPEED_MPS: f64 = 4.29238253634111;
pub const BENCHMARK_CAPSIZE_SPEED_MPS: f64 = 6.02426201538837;

/// Basu-Mandal, Chatterjee & Papadopoulos (2007), Table 1, converted to
/// Moore's coordinates (q: x, y, yaw, roll, pitch, rear wheel, steer, front
/// wheel; u = q̇), as in the public test suites of sympy-based models.
pub const BASU_MANDAL_Q: [f64; 8] =
    [0.0, -0.17447337661787718, 0.0, 0.6206670416476966, 0.3300446174593725, 0.0, -0.2311385135743, 0.0];
pub const BASU_MANDAL_U: [f64; 8] = [
    2.6703213326046784,
    -2.453592884421596e-14,
    -0.7830033527065,
    -0.6068425835418,
    0.0119185528069,
    -8.912989661489,
    -0.4859824687093,
    -8.0133620584155,
];
pub const BASU_MANDAL_UDOT: [f64; 8] = [
    0.5903429412631302,
    -2.090870556233152,
    -0.8353281706376822,
    7.855528112824374,
    -0.12055438978863461,
    -1.8472554144218631,
    4.6198904039391895,
    -2.4548072904552343,
];
