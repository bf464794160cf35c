//! Fitting one of the gesture rules' small networks ([`Mlp`]): a logistic loss on targets in
//! [0, 1], minibatch Adam from a fixed seed, so that the same data gives the same weights.

use pawlink_gestures::fingers::{HIDDEN, Mlp};

/// Passes over the data.
const EPOCHS: usize = 30;
/// Samples per Adam step.
const BATCH: usize = 1024;
const LEARNING_RATE: f64 = 0.003;
const WEIGHT_DECAY: f64 = 1e-3;

/// A small deterministic generator (xorshift64).
pub struct Rng(u64);

impl Rng {
    /// A generator from a non-zero seed.
    pub fn new(seed: u64) -> Rng {
        Rng(seed.max(1))
    }

    /// Uniform in [0, 1).
    pub fn unit(&mut self) -> f64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }

    /// Uniform in [−bound, bound).
    pub fn symmetric(&mut self, bound: f64) -> f64 {
        (self.unit() * 2.0 - 1.0) * bound
    }

    /// Standard normal (Box–Muller).
    pub fn normal(&mut self) -> f64 {
        let u = self.unit().max(1e-300);
        (-2.0 * u.ln()).sqrt() * (std::f64::consts::TAU * self.unit()).cos()
    }

    /// A uniformly shuffled `0..n`.
    fn permutation(&mut self, n: usize) -> Vec<usize> {
        let mut order: Vec<usize> = (0..n).collect();
        for i in (1..n).rev() {
            let j = ((self.unit() * (i + 1) as f64) as usize).min(i);
            order.swap(i, j);
        }
        order
    }
}

/// The network fitted to `data` (standardised inputs and their targets).
pub fn fit<const I: usize>(data: &[([f64; I], f64)], seed: u64) -> Mlp<I> {
    let mut rng = Rng::new(seed);
    let in_bound = 1.0 / (I as f64).sqrt();
    let out_bound = 1.0 / (HIDDEN as f64).sqrt();
    let mut net = Mlp {
        w1: std::array::from_fn(|_| std::array::from_fn(|_| rng.symmetric(in_bound))),
        b1: std::array::from_fn(|_| rng.symmetric(in_bound)),
        w2: std::array::from_fn(|_| rng.symmetric(out_bound)),
        b2: rng.symmetric(out_bound),
    };
    let mut adam = Adam::new(parameter_count::<I>());
    for _ in 0..EPOCHS {
        for batch in rng.permutation(data.len()).chunks(BATCH) {
            let mut grad = gradient(&net, data, batch);
            let mut params = flatten(&net);
            for (g, p) in grad.iter_mut().zip(&params) {
                *g += WEIGHT_DECAY * p;
            }
            adam.step(&mut params, &grad);
            net = unflatten(&params);
        }
    }
    net
}

/// The mean logistic loss's gradient over `batch`, flattened as [`flatten`] lays parameters out.
fn gradient<const I: usize>(net: &Mlp<I>, data: &[([f64; I], f64)], batch: &[usize]) -> Vec<f64> {
    let mut grad = vec![0.0; parameter_count::<I>()];
    let n = batch.len() as f64;
    for &k in batch {
        let (z, target) = &data[k];
        let (h, out) = net.forward(z);
        let d_out = (1.0 / (1.0 + (-out).exp()) - target) / n;
        for j in 0..HIDDEN {
            grad[HIDDEN * I + HIDDEN + j] += d_out * h[j];
            let da = d_out * net.w2[j] * (1.0 - h[j] * h[j]);
            for (g, v) in grad[j * I..(j + 1) * I].iter_mut().zip(z) {
                *g += da * v;
            }
            grad[HIDDEN * I + j] += da;
        }
        grad[HIDDEN * I + 2 * HIDDEN] += d_out;
    }
    grad
}

fn parameter_count<const I: usize>() -> usize {
    HIDDEN * I + 2 * HIDDEN + 1
}

/// The parameters in one vector: `w1` row by row, `b1`, `w2`, `b2`.
fn flatten<const I: usize>(net: &Mlp<I>) -> Vec<f64> {
    let mut p: Vec<f64> = net.w1.iter().flatten().copied().collect();
    p.extend_from_slice(&net.b1);
    p.extend_from_slice(&net.w2);
    p.push(net.b2);
    p
}

fn unflatten<const I: usize>(p: &[f64]) -> Mlp<I> {
    Mlp {
        w1: std::array::from_fn(|j| std::array::from_fn(|i| p[j * I + i])),
        b1: std::array::from_fn(|j| p[HIDDEN * I + j]),
        w2: std::array::from_fn(|j| p[HIDDEN * I + HIDDEN + j]),
        b2: p[HIDDEN * I + 2 * HIDDEN],
    }
}

/// Adam with the usual constants.
struct Adam {
    m: Vec<f64>,
    v: Vec<f64>,
    t: i32,
}

impl Adam {
    fn new(n: usize) -> Adam {
        Adam { m: vec![0.0; n], v: vec![0.0; n], t: 0 }
    }

    fn step(&mut self, params: &mut [f64], grad: &[f64]) {
        const B1: f64 = 0.9;
        const B2: f64 = 0.999;
        self.t += 1;
        for ((p, g), (m, v)) in params.iter_mut().zip(grad).zip(self.m.iter_mut().zip(self.v.iter_mut())) {
            *m = B1 * *m + (1.0 - B1) * g;
            *v = B2 * *v + (1.0 - B2) * g * g;
            let m_hat = *m / (1.0 - B1.powi(self.t));
            let v_hat = *v / (1.0 - B2.powi(self.t));
            *p -= LEARNING_RATE * m_hat / (v_hat.sqrt() + 1e-8);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_separable_target_is_learned() {
        let mut rng = Rng::new(7);
        let data: Vec<([f64; 2], f64)> = (0..4000)
            .map(|_| {
                let z = [rng.normal(), rng.normal()];
                (z, f64::from(u8::from(z[0] + z[1] > 0.0)))
            })
            .collect();
        let net = fit(&data, 1);
        let right = data.iter().filter(|(z, t)| (net.forward(z).1 > 0.0) == (*t > 0.5)).count();
        assert!(right as f64 / data.len() as f64 > 0.97, "{right} of {}", data.len());
    }

    #[test]
    fn flatten_and_unflatten_agree() {
        let mut rng = Rng::new(3);
        let net: Mlp<3> = Mlp {
            w1: std::array::from_fn(|_| std::array::from_fn(|_| rng.normal())),
            b1: std::array::from_fn(|_| rng.normal()),
            w2: std::array::from_fn(|_| rng.normal()),
            b2: rng.normal(),
        };
        assert_eq!(unflatten::<3>(&flatten(&net)), net);
    }
}
