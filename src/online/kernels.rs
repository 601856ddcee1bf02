//! The seed kernels' ISR arithmetic (isr-kernel/kernels/C40SDOF.C, C40DDOF.C), written as
//! the compiled code evaluates it: each C assignment to a global is a store (`mem`), each
//! expression is left to right in registers, the operands in the order of the compiler's
//! instructions (`c40emu cc` on the kernel shows them). In `Double` the same text is plain
//! double arithmetic.

use super::arith::Arith;

/// The printed 4th-order Butterworth low-pass of both inputs (C40SDOF.C: 20 Hz,
/// C40DDOF.C: 75 Hz at 4 kHz): `F = c1·y1 − c2·y2 + c3·y3 − c4·y4 + s·(b0·x + … + b4·x4)`.
pub struct Butterworth {
    pub c: [&'static str; 4],
    pub b: [&'static str; 5],
    pub scale: &'static str,
}

/// C40SDOF.C's filter (wc = 20 Hz).
pub const SDOF_FILTER: Butterworth = Butterworth {
    c: ["3.917907865", "5.757076379", "3.760349508", "0.921181929"],
    b: ["5.845142437", "23.380569747", "35.070854487", "23.380569747", "5.845142437"],
    scale: "1.0e-08",
};

/// C40DDOF.C's filter (wc = 75 Hz; the last coefficient has one digit more, as printed).
pub const DDOF_FILTER: Butterworth = Butterworth {
    c: ["3.692234261", "5.123180777", "3.165651468", "0.734870850"],
    b: ["0.103686192", "0.414744770", "0.622117156", "0.414744770", "0.1036861926"],
    scale: "1.0e-04",
};

/// A filter's constants as the arithmetic holds them (converted once: the compiler places
/// them in its constant table once).
pub struct Coeffs<V> {
    c: [V; 4],
    b: [V; 5],
    scale: V,
}

impl Butterworth {
    pub fn resolve<A: Arith>(&self, a: &mut A) -> Coeffs<A::V> {
        Coeffs { c: self.c.map(|t| a.k(t)), b: self.b.map(|t| a.k(t)), scale: a.k(self.scale) }
    }
}

/// One channel's filter state: `x` = [xa, xa1 … xa4], `y` = [ya1 … ya4], `out` = FY.
pub struct Channel<V> {
    /// Also C40DDOFF.C's band-pass input taps (it reuses the low-pass's xa…xa4, xf…xf4).
    pub x: [V; 5],
    y: [V; 4],
    pub out: V,
}

impl<V: Copy> Channel<V> {
    pub fn new(z: V) -> Self {
        Channel { x: [z; 5], y: [z; 4], out: z }
    }

    /// One ISR's filter step on input `t` (TY or TU); `on: false` is `--kernel-opt
    /// filter=off` (`FY=TY;`).
    pub fn step<A: Arith<V = V>>(&mut self, a: &mut A, f: &Coeffs<V>, t: V, on: bool) {
        if !on {
            self.out = t;
            return;
        }
        self.x = [t, self.x[0], self.x[1], self.x[2], self.x[3]];
        self.y = [self.out, self.y[0], self.y[1], self.y[2]];
        let mut acc = a.mul(f.c[0], self.y[0]);
        for i in 1..4 {
            let p = a.mul(f.c[i], self.y[i]);
            acc = if i % 2 == 1 { a.sub(acc, p) } else { a.add(acc, p) };
        }
        let mut inner = a.mul(f.b[0], self.x[0]);
        for i in 1..5 {
            let p = a.mul(f.b[i], self.x[i]);
            inner = a.add(inner, p);
        }
        let scaled = a.mul(inner, f.scale);
        let v = a.add(acc, scaled);
        self.out = a.mem(v);
    }
}

/// One mode as the kernels compute it: ω (rad/s), ζ and the modal constant.
#[derive(Clone, Copy, Debug)]
pub struct Mode<V> {
    pub omega: V,
    pub zeta: V,
    pub ms: V,
}

/// `W = W + e·α·(P/val)` for each weight, as compiled: DIV_F40 first, then (e·α)·q + W.
fn nlms<A: Arith>(a: &mut A, w: &mut [A::V], p: &[A::V], alpha: A::V, yk: A::V) {
    let mut val = a.mul(p[0], p[0]);
    for &pi in &p[1..] {
        let sq = a.mul(pi, pi);
        val = a.add(val, sq);
    }
    let val = a.mem(val);
    let mut yout = a.mul(p[0], w[0]);
    for (pi, wi) in p.iter().zip(w.iter()).skip(1) {
        let t = a.mul(*pi, *wi);
        yout = a.add(yout, t);
    }
    let yout = a.mem(yout);
    let e = a.sub(yk, yout);
    let e = a.mem(e);
    for (wi, &pi) in w.iter_mut().zip(p) {
        let q = a.div(pi, val);
        let ea = a.mul(e, alpha);
        let t = a.mul(ea, q);
        let s = a.add(t, *wi);
        *wi = a.mem(s);
    }
}

/// `uk-(2*uk1)+uk2` (LDF 2.0, MPYF uk1, SUBRF uk, ADDF uk2).
fn second_difference<A: Arith>(a: &mut A, uk: A::V, uk1: A::V, uk2: A::V) -> A::V {
    let two = a.k("2.0");
    let t = a.mul(two, uk1);
    let d = a.sub(uk, t);
    let s = a.add(d, uk2);
    a.mem(s)
}

/// ω, ζ and the modal constant of one section (eq. 2.8–2.10 as C40SDOF.C and C40DDOF.C
/// write them): `2*fs*sqrt((1+a1+a2)/(1-a1+a2))`, `2*fs*(1-a2)/(ω*(1-a1+a2))`,
/// `4*b/(1-a1+a2)`; ω is read back from memory (a global or an array element).
fn modal<A: Arith>(a: &mut A, b: A::V, a1: A::V, a2: A::V, fs: A::V) -> Mode<A::V> {
    let one = a.k("1.0");
    let two = a.k("2.0");
    let four = a.k("4.0");
    let den = |a: &mut A| {
        let t = a.sub(one, a1);
        a.add(t, a2)
    };
    let num = {
        let t = a.add(one, a1);
        a.add(t, a2)
    };
    let d = den(a);
    let temp = a.div(num, d);
    let temp = a.mem(temp);
    let r = a.sqrt(temp);
    let tf = a.mul(two, fs);
    let omega = a.mul(tf, r);
    let omega = a.mem(omega);
    let tf = a.mul(two, fs);
    let om = a.sub(one, a2);
    let n = a.mul(tf, om);
    let d = den(a);
    let d = a.mul(d, omega);
    let zeta = a.div(n, d);
    let zeta = a.mem(zeta);
    let fb = a.mul(four, b);
    let d = den(a);
    let ms = a.div(fb, d);
    let ms = a.mem(ms);
    Mode { omega, zeta, ms }
}

/// C40SDOF.C's identification state (its globals yk…, uk…, W1–W3).
pub struct Sdof<V> {
    yk: [V; 3],
    uk: [V; 3],
    pub w: [V; 3],
}

impl<V: Copy> Sdof<V> {
    pub fn new(z: V) -> Self {
        Sdof { yk: [z; 3], uk: [z; 3], w: [z; 3] }
    }

    /// One identification step (`counter == N`) on the filtered FY, FU.
    pub fn step<A: Arith<V = V>>(&mut self, a: &mut A, fy: V, fu: V, alpha: V, fs: V) -> Mode<V> {
        self.yk = [fy, self.yk[0], self.yk[1]];
        self.uk = [fu, self.uk[0], self.uk[1]];
        let p1 = second_difference(a, self.uk[0], self.uk[1], self.uk[2]);
        let p = [p1, self.yk[1], self.yk[2]];
        nlms(a, &mut self.w, &p, alpha, self.yk[0]);
        let b = self.w[0];
        let a1 = a.neg(self.w[1]);
        let a1 = a.mem(a1);
        let a2 = a.neg(self.w[2]);
        let a2 = a.mem(a2);
        modal(a, b, a1, a2, fs)
    }
}

/// C40DDOF.C's identification state: yk…yk4, uk…uk2, vk2…vk4, W1–W7 and the Newton
/// iterate Xo (initialized 0.5, warm-started across ISR calls: 11 iterations each).
pub struct Ddof<V> {
    yk: [V; 5],
    uk: [V; 3],
    vk: [V; 3],
    pub w: [V; 7],
    xo: V,
}

impl<V: Copy> Ddof<V> {
    pub fn new<A: Arith<V = V>>(a: &mut A) -> Self {
        let z = a.zero();
        let xo = a.k("0.5");
        Ddof { yk: [z; 5], uk: [z; 3], vk: [z; 3], w: [z; 7], xo }
    }

    /// One identification step; the two modes as C40DDOF.C stores them (count2 == 1: every
    /// step).
    pub fn step<A: Arith<V = V>>(&mut self, a: &mut A, fy: V, fu: V, alpha: V, fs: V) -> [Mode<V>; 2] {
        self.yk = [fy, self.yk[0], self.yk[1], self.yk[2], self.yk[3]];
        self.uk = [fu, self.uk[0], self.uk[1]];
        let v = second_difference(a, self.uk[0], self.uk[1], self.uk[2]);
        self.vk = [v, self.vk[0], self.vk[1]];
        let p = [self.yk[1], self.yk[2], self.yk[3], self.yk[4], self.vk[0], self.vk[1], self.vk[2]];
        nlms(a, &mut self.w, &p, alpha, self.yk[0]);
        let xn = self.newton(a);
        let [w1, _, w3, w4, w5, _, w7] = self.w;
        let a12 = xn;
        let nw4 = a.neg(w4);
        let a22 = a.div(nw4, a12);
        let a22 = a.mem(a22);
        let t = a.mul(a22, w1);
        let n = a.sub(t, w3);
        let d = a.sub(a12, a22);
        let a21 = a.div(n, d);
        let a21 = a.mem(a21);
        let nw1 = a.neg(w1);
        let a11 = a.sub(nw1, a21);
        let a11 = a.mem(a11);
        let t = a.mul(a22, w5);
        let n = a.sub(t, w7);
        let d = a.sub(a22, a12);
        let b2 = a.div(n, d);
        let b2 = a.mem(b2);
        let b1 = a.sub(w5, b2);
        let b1 = a.mem(b1);
        [modal(a, b1, a11, a12, fs), modal(a, b2, a21, a22, fs)]
    }

    /// The 11 Newton steps on eq. 2.26's sextic (C40DDOF.C, with its fix of the last sign):
    /// `Xn = Xo - fxo/fxop; Xo = Xn`, Xo read from memory at each step.
    fn newton<A: Arith<V = V>>(&mut self, a: &mut A) -> V {
        let w = [self.w[0], self.w[1], self.w[2], self.w[3]];
        let mut xn = self.xo;
        for _ in 0..=10 {
            let x = self.xo;
            let f = sextic(a, &w, x);
            let fxo = a.mem(f);
            let g = sextic_slope(a, &w, x);
            let fxop = a.mem(g);
            let q = a.div(fxo, fxop);
            let d = a.sub(x, q);
            xn = a.mem(d);
            self.xo = xn;
        }
        xn
    }
}

/// `v·x·x…` (n times), as `…*Xo*Xo` compiles: MPYF @_Xo once per factor.
fn times_x<A: Arith>(a: &mut A, mut v: A::V, x: A::V, n: usize) -> A::V {
    for _ in 0..n {
        v = a.mul(v, x);
    }
    v
}

/// The sextic's coefficients, each as its parenthesized C: `(W1*W3+W4)`,
/// `(2*W2*W4-(W3*W3)+W4*W1*W1)`, `(-W1*W3*W4-W4*W4)`, `(W2*W4*W4)`.
fn coefficients<A: Arith>(a: &mut A, w: &[A::V; 4]) -> [A::V; 4] {
    let [w1, w2, w3, w4] = *w;
    let t = a.mul(w1, w3);
    let c4 = a.add(t, w4);
    let two = a.k("2.0");
    let t = a.mul(two, w2);
    let t = a.mul(t, w4);
    let s = a.mul(w3, w3);
    let t = a.sub(t, s);
    let u = a.mul(w4, w1);
    let u = a.mul(u, w1);
    let c3 = a.add(t, u);
    let t = a.neg(w1);
    let t = a.mul(t, w3);
    let t = a.mul(t, w4);
    let s = a.mul(w4, w4);
    let c2 = a.sub(t, s);
    let t = a.mul(w2, w4);
    let c1 = a.mul(t, w4);
    [c4, c3, c2, c1]
}

/// `fxo`: `Xo⁶ + W2·Xo⁵ + c4·Xo⁴ + c3·Xo³ + c2·Xo² + c1·Xo − W4³`, left to right. Each
/// coefficient is recomputed where it appears, as the compiled code does (same bits).
fn sextic<A: Arith>(a: &mut A, w: &[A::V; 4], x: A::V) -> A::V {
    let mut f = times_x(a, x, x, 5);
    let t = times_x(a, w[1], x, 5);
    f = a.add(f, t);
    let c = coefficients(a, w);
    for (k, ck) in c.iter().enumerate() {
        let t = times_x(a, *ck, x, 4 - k);
        f = a.add(f, t);
    }
    let t = a.mul(w[3], w[3]);
    let t = a.mul(t, w[3]);
    a.sub(f, t)
}

/// `fxop`: `6·Xo⁵ + W2·5·Xo⁴ + c4·4·Xo³ + c3·3·Xo² + c2·2·Xo + c1`, left to right.
fn sextic_slope<A: Arith>(a: &mut A, w: &[A::V; 4], x: A::V) -> A::V {
    let six = a.k("6.0");
    let mut g = times_x(a, six, x, 5);
    let five = a.k("5.0");
    let t = a.mul(w[1], five);
    let t = times_x(a, t, x, 4);
    g = a.add(g, t);
    let c = coefficients(a, w);
    for (k, text) in ["4.0", "3.0", "2.0"].iter().enumerate() {
        let m = a.k(text);
        let t = a.mul(c[k], m);
        let t = times_x(a, t, x, 3 - k);
        g = a.add(g, t);
    }
    a.add(g, c[3])
}
