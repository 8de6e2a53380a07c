//! The same two-lane chain (six operations a lane, the lanes as `[f64; 2]`, `core` only,
//! no `unsafe`) with its results stored to adjacent or to scattered places, and its
//! inputs loaded from adjacent or scattered ones: `tools/bench/lanes.sh` counts the packed
//! (`..pd`) and scalar (`..sd`) arithmetic LLVM makes of each.
#![no_std]

#[derive(Clone, Copy)]
pub struct V2([f64; 2]);

impl V2 {
    #[inline(always)]
    fn new(a: f64, b: f64) -> Self {
        V2([a, b])
    }
    #[inline(always)]
    fn add(self, o: Self) -> Self {
        V2([self.0[0] + o.0[0], self.0[1] + o.0[1]])
    }
    #[inline(always)]
    fn sub(self, o: Self) -> Self {
        V2([self.0[0] - o.0[0], self.0[1] - o.0[1]])
    }
    #[inline(always)]
    fn mul(self, o: Self) -> Self {
        V2([self.0[0] * o.0[0], self.0[1] * o.0[1]])
    }
}

#[inline(always)]
fn chain(a: V2, b: V2, c: V2, d: f64) -> [V2; 3] {
    let x1 = a.mul(V2::new(0.3, -0.3));
    let x2 = x1.add(b.mul(c));
    let x3 = x2.mul(x2).sub(a);
    let x4 = x3.mul(V2::new(d, d));
    let x5 = x4.add(x1.mul(V2::new(1.5, 2.5)));
    let x6 = x5.mul(x3).sub(x2.mul(c));
    [x4, x6, x5]
}

/// Inputs scattered (the two limbs' joints), outputs adjacent.
#[no_mangle]
pub fn gather_adjacent(q: &[f64; 8], o: &mut [f64; 20]) {
    let [x4, x6, x5] = chain(
        V2::new(q[0], q[4]),
        V2::new(q[1], q[5]),
        V2::new(q[2], q[6]),
        q[3],
    );
    (o[0], o[1]) = (x4.0[0], x4.0[1]);
    (o[4], o[5]) = (x6.0[0], x6.0[1]);
    (o[8], o[9]) = (x5.0[0], x5.0[1]);
}

/// Inputs scattered, outputs scattered (a regressor's columns of two bodies).
#[no_mangle]
pub fn gather_scatter(q: &[f64; 8], o: &mut [f64; 20]) {
    let [x4, x6, x5] = chain(
        V2::new(q[0], q[4]),
        V2::new(q[1], q[5]),
        V2::new(q[2], q[6]),
        q[3],
    );
    (o[0], o[7]) = (x4.0[0], x4.0[1]);
    (o[3], o[11]) = (x6.0[0], x6.0[1]);
    (o[5], o[17]) = (x5.0[0], x5.0[1]);
}
