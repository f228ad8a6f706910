//! The baseline: the single-gyroscope equations written by hand, as a
//! careful engineer would — parameter groups precomputed, sin/cos of each
//! angle once, shared products factored. The generated code must be as
//! fast as this (the benchmark runs both in the same run).

use crate::single_gyro::Params;

/// Hand-written single-gyroscope model (thesis Section 4.2, corrected).
#[derive(Clone, Copy, Debug)]
pub struct Hand {
    a1: f64,
    a2: f64,
    two_a2: f64,
    a3: f64,
    a4: f64,
    a5: f64,
    i_wzz: f64,
    b_phi: f64,
    b_alpha: f64,
    b_gamma: f64,
}

impl Hand {
    /// Precomputes the groups.
    pub fn new(p: &Params) -> Hand {
        let mgw = p.m_G + p.m_W;
        let a1 = p.I_Hxx
            + p.I_Gxx
            + p.I_Wxx
            + p.m_H * (p.y_H * p.y_H + p.z_H * p.z_H)
            + mgw * (p.y_G * p.y_G + p.z_G * p.z_G);
        let a2 = p.I_Gzz + p.I_Wzz - p.I_Gxx - p.I_Wxx;
        Hand {
            a1,
            a2,
            two_a2: 2.0 * a2,
            a3: p.g * (p.m_H * p.z_H + mgw * p.z_G),
            a4: p.g * (p.m_H * p.y_H + mgw * p.y_G),
            a5: p.I_Gyy + p.I_Wxx,
            i_wzz: p.I_Wzz,
            b_phi: p.b_phi,
            b_alpha: p.b_alpha,
            b_gamma: p.b_gamma,
        }
    }

    /// `tau` for `q = [phi, alpha, gamma]`.
    #[inline]
    pub fn inverse_dynamics(&self, q: &[f64; 3], qd: &[f64; 3], qdd: &[f64; 3]) -> [f64; 3] {
        let (sp, cp) = q[0].sin_cos();
        let (sa, ca) = q[1].sin_cos();
        let [pd, ad, gd] = *qd;
        let [pdd, add, gdd] = *qdd;
        let sc_pd = sa * ca * pd;
        let ca_pd = ca * pd;
        let tau_phi = (self.a1 + self.a2 * sa * sa) * pdd
            + self.i_wzz * (sa * gdd + ca * ad * gd)
            + self.two_a2 * sc_pd * ad
            + self.b_phi * pd
            + self.a4 * cp
            - self.a3 * sp;
        let tau_alpha = self.a5 * add - (self.i_wzz * gd + self.a2 * sa * pd) * ca_pd + self.b_alpha * ad;
        let tau_gamma = self.i_wzz * (sa * pdd + gdd + ca_pd * ad) + self.b_gamma * gd;
        [tau_phi, tau_alpha, tau_gamma]
    }
}
