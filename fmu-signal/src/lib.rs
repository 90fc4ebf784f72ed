//! Signal sources: a constant, a sine, a ramp and a sampled table, with their exact time
//! derivative. One code for the co-simulation engine's built-in sources (`cosim::source`) and for
//! `Signal.fmu` ([`SignalFmu`]), which stands in for them in an exported SSP package.
//!
//! The table interpolates as FMPy's `Input` does, so a run fed from a CSV gives FMPy's numbers:
//! linear between samples as `w0 v0 + w1 v1` with `w0 = (t1 - t) / (t1 - t0)`, `w1 = 1 - w0`; the
//! first and last samples held outside the record; a repeated time is a step (from that time on
//! the later sample holds). The slope is that of the segment.

use fmi2_slave::{Model, StepError, Variable};
use serde::{Deserialize, Serialize};

/// y = offset + amplitude sin(2 pi frequency (t - delay) + phase) for t >= delay, else
/// offset + amplitude sin(phase): (y, dy/dt, d2y/dt2).
pub fn sine(t: f64, amplitude: f64, frequency: f64, phase: f64, offset: f64, delay: f64) -> [f64; 3] {
    if t < delay {
        return [offset + amplitude * phase.sin(), 0.0, 0.0];
    }
    let w = 2.0 * std::f64::consts::PI * frequency;
    let a = w * (t - delay) + phase;
    [offset + amplitude * a.sin(), amplitude * w * a.cos(), -amplitude * w * w * a.sin()]
}

/// y = offset + slope t: (y, dy/dt, d2y/dt2).
pub fn ramp(t: f64, slope: f64, offset: f64) -> [f64; 3] {
    [offset + slope * t, slope, 0.0]
}

/// (value, slope) of the samples `(time, values)` at `t` (see the module text). `time` must not
/// decrease and not be empty.
pub fn interpolate(time: &[f64], values: &[f64], t: f64) -> (f64, f64) {
    locate(time, t).apply(time, values, t)
}

/// Where `t` falls in `time`: it depends on the time axis only, so the columns of one table
/// share it (one search for all of them).
#[derive(Debug, Clone, Copy)]
pub enum Located {
    /// This sample holds (before the first, after the last, at a repeated time).
    Hold(usize),
    /// This sample and the slope of its segment (a repeated time: the later sample, from then on).
    Step(usize),
    /// Between samples i - 1 and i.
    Between(usize),
}

pub fn locate(time: &[f64], t: f64) -> Located {
    let n = time.len();
    // numpy's searchsorted (left): the first sample at or after t.
    let mut i0 = time.partition_point(|&x| x < t);
    if n < 2 || i0 == 0 {
        return Located::Hold(0);
    }
    if i0 == n {
        return Located::Hold(n - 1);
    }
    if isclose(t, time[i0]) && i0 < n - 1 && isclose(time[i0], time[i0 + 1]) {
        while i0 < n - 1 && isclose(time[i0], time[i0 + 1]) {
            i0 += 1;
        }
        return Located::Step(i0);
    }
    Located::Between(i0)
}

impl Located {
    /// (value, slope) of the column `values` (as long as `time`) at the located time.
    pub fn apply(self, time: &[f64], values: &[f64], t: f64) -> (f64, f64) {
        let n = time.len();
        match self {
            Located::Hold(i) => (values[i], 0.0),
            Located::Step(i) => (values[i], if i + 1 < n { (values[i + 1] - values[i]) / (time[i + 1] - time[i]) } else { 0.0 }),
            Located::Between(i0) => {
                let (t0, t1) = (time[i0 - 1], time[i0]);
                let w0 = (t1 - t) / (t1 - t0);
                let w1 = 1.0 - w0;
                (w0 * values[i0 - 1] + w1 * values[i0], (values[i0] - values[i0 - 1]) / (t1 - t0))
            }
        }
    }
}

/// Python's math.isclose with its defaults as FMPy calls it (rel 1e-9, abs 0).
fn isclose(a: f64, b: f64) -> bool {
    a == b || (a - b).abs() <= 1e-9 * a.abs().max(b.abs())
}

/// Samples the FMU can hold (`t1`.., `y1`..; `n` of them used).
pub const TABLE_CAPACITY: usize = 256;

pub const KIND_CONSTANT: i32 = 0;
pub const KIND_SINE: i32 = 1;
pub const KIND_RAMP: i32 = 2;
pub const KIND_TABLE: i32 = 3;

#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct SignalFmu {
    pub kind: i32,
    pub value: f64,
    pub amplitude: f64,
    pub frequency: f64,
    pub phase: f64,
    pub offset: f64,
    pub delay: f64,
    pub slope: f64,
    pub n: i32,
    pub t: Vec<f64>,
    pub y: Vec<f64>,
    out: [f64; 2],
}

impl Default for SignalFmu {
    fn default() -> Self {
        SignalFmu {
            kind: KIND_CONSTANT,
            value: 0.0,
            amplitude: 0.0,
            frequency: 0.0,
            phase: 0.0,
            offset: 0.0,
            delay: 0.0,
            slope: 0.0,
            n: 0,
            t: vec![0.0; TABLE_CAPACITY],
            y: vec![0.0; TABLE_CAPACITY],
            out: [0.0; 2],
        }
    }
}

impl SignalFmu {
    /// (y, dy/dt) at t.
    pub fn evaluate(&self, t: f64) -> Result<[f64; 2], String> {
        Ok(match self.kind {
            KIND_CONSTANT => [self.value, 0.0],
            KIND_SINE => {
                let [y, dy, _] = sine(t, self.amplitude, self.frequency, self.phase, self.offset, self.delay);
                [y, dy]
            }
            KIND_RAMP => [self.offset + self.slope * t, self.slope],
            KIND_TABLE => {
                let n = usize::try_from(self.n).ok().filter(|n| (1..=TABLE_CAPACITY).contains(n)).ok_or_else(|| format!("n = {} is invalid: allowed 1..={TABLE_CAPACITY} samples for kind = 3 (table)", self.n))?;
                if let Some(i) = (1..n).find(|&i| self.t[i] < self.t[i - 1]) {
                    return Err(format!("t{} = {} is before t{i} = {}: the table's times must not decrease", i + 1, self.t[i], self.t[i - 1]));
                }
                let (y, dy) = interpolate(&self.t[..n], &self.y[..n], t);
                [y, dy]
            }
            k => return Err(format!("kind = {k} is invalid: allowed 0 (constant), 1 (sine), 2 (ramp), 3 (table)")),
        })
    }
}

fn t_get<const I: usize>(m: &SignalFmu) -> f64 {
    m.t[I]
}
fn t_set<const I: usize>(m: &mut SignalFmu, v: f64) {
    m.t[I] = v;
}
fn y_get<const I: usize>(m: &SignalFmu) -> f64 {
    m.y[I]
}
fn y_set<const I: usize>(m: &mut SignalFmu, v: f64) {
    m.y[I] = v;
}

/// The table's parameters, 1-based like FMI array names (t1 is sample 0; fmi2-slave allows no brackets).
macro_rules! table_variables {
    ($($i:literal)*) => {
        vec![
            $(Variable::parameter(concat!("t", $i), "table: sample time", t_get::<{ $i - 1 }>, t_set::<{ $i - 1 }>).unit("s"),)*
            $(Variable::parameter(concat!("y", $i), "table: sample value", y_get::<{ $i - 1 }>, y_set::<{ $i - 1 }>),)*
        ]
    };
}

impl Model for SignalFmu {
    const NAME: &'static str = "Signal";
    const DESCRIPTION: &'static str = "Signal source: constant, sine, ramp or sampled table (linear interpolation), output y and its rate dy";
    const DOCUMENTATION: &'static str = r#"
# Signal source (fmu-signal)

One output `y` and its time derivative `dy`, functions of time only (`dependencies=""`), at the
communication time `t` (absolute simulation time):

- `kind = 0` constant: `y = value`, `dy = 0`;
- `kind = 1` sine: `y = offset + amplitude sin(2 pi frequency (t - delay) + phase)` for
  `t >= delay`, else `offset + amplitude sin(phase)` (then `dy = 0`);
- `kind = 2` ramp: `y = offset + slope t`, `dy = slope`;
- `kind = 3` table: `n` samples `(t<i>, y<i>)`, i = 1..n, times not decreasing, interpolated linearly as
  `w0 y0 + w1 y1` (`w0 = (t1 - t)/(t1 - t0)`, `w1 = 1 - w0`), the first and last values held
  outside, a repeated time a step (the later sample from that time on); `dy` is the segment's
  slope. The same rule as FMPy's input interpolation.

It is the same code as the co-simulation harness's built-in sources, so an SSP package that
replaces a built-in source by this FMU carries the same signal.
"#;
    const DEFAULT_STEP: f64 = 1e-3;
    const DEFAULT_STOP: f64 = 10.0;

    fn variables() -> Vec<Variable<Self>> {
        let mut v = vec![
            Variable::integer_parameter("kind", "0 constant, 1 sine, 2 ramp, 3 table", |m: &SignalFmu| m.kind, |m: &mut SignalFmu, v| m.kind = v).range(0.0, 3.0),
            Variable::parameter("value", "constant: y", |m: &SignalFmu| m.value, |m: &mut SignalFmu, v| m.value = v),
            Variable::parameter("amplitude", "sine: amplitude", |m: &SignalFmu| m.amplitude, |m: &mut SignalFmu, v| m.amplitude = v),
            Variable::parameter("frequency", "sine: frequency", |m: &SignalFmu| m.frequency, |m: &mut SignalFmu, v| m.frequency = v).unit("Hz").min(0.0),
            Variable::parameter("phase", "sine: phase at t = delay", |m: &SignalFmu| m.phase, |m: &mut SignalFmu, v| m.phase = v).unit("rad"),
            Variable::parameter("offset", "sine, ramp: offset", |m: &SignalFmu| m.offset, |m: &mut SignalFmu, v| m.offset = v),
            Variable::parameter("delay", "sine: start time of the oscillation", |m: &SignalFmu| m.delay, |m: &mut SignalFmu, v| m.delay = v).unit("s"),
            Variable::parameter("slope", "ramp: dy/dt", |m: &SignalFmu| m.slope, |m: &mut SignalFmu, v| m.slope = v),
            Variable::integer_parameter("n", "table: number of samples used", |m: &SignalFmu| m.n, |m: &mut SignalFmu, v| m.n = v).range(0.0, TABLE_CAPACITY as f64),
        ];
        v.extend(table_variables!(1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 60 61 62 63 64 65 66 67 68 69 70 71 72 73 74 75 76 77 78 79 80 81 82 83 84 85 86 87 88 89 90 91 92 93 94 95 96 97 98 99 100 101 102 103 104 105 106 107 108 109 110 111 112 113 114 115 116 117 118 119 120 121 122 123 124 125 126 127 128 129 130 131 132 133 134 135 136 137 138 139 140 141 142 143 144 145 146 147 148 149 150 151 152 153 154 155 156 157 158 159 160 161 162 163 164 165 166 167 168 169 170 171 172 173 174 175 176 177 178 179 180 181 182 183 184 185 186 187 188 189 190 191 192 193 194 195 196 197 198 199 200 201 202 203 204 205 206 207 208 209 210 211 212 213 214 215 216 217 218 219 220 221 222 223 224 225 226 227 228 229 230 231 232 233 234 235 236 237 238 239 240 241 242 243 244 245 246 247 248 249 250 251 252 253 254 255 256));
        v.push(Variable::output("y", "the signal", |m: &SignalFmu| m.out[0]));
        v.push(Variable::output("dy", "its time derivative", |m: &SignalFmu| m.out[1]));
        v
    }

    fn initialize(&mut self, start_time: f64) -> Result<(), String> {
        self.out = self.evaluate(start_time)?;
        Ok(())
    }

    fn do_step(&mut self, time: f64, step: f64) -> Result<(), StepError> {
        self.out = self.evaluate(time + step).map_err(StepError::Error)?;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn table_interpolates_as_fmpy_holds_outside_and_steps_at_repeated_times() {
        let t = [0.0, 1.0, 1.0, 3.0];
        let y = [0.0, 2.0, 5.0, 1.0];
        assert_eq!(interpolate(&t, &y, -1.0), (0.0, 0.0));
        assert_eq!(interpolate(&t, &y, 0.25), (0.75 * 0.0 + 0.25 * 2.0, 2.0));
        // At the repeated time the later sample holds, with the following segment's slope.
        assert_eq!(interpolate(&t, &y, 1.0), (5.0, -2.0));
        assert_eq!(interpolate(&t, &y, 2.0), (0.5 * 5.0 + 0.5 * 1.0, -2.0));
        assert_eq!(interpolate(&t, &y, 4.0), (1.0, 0.0));
    }

    #[test]
    fn the_fmu_model_gives_the_library_functions() {
        let mut m = SignalFmu { kind: KIND_SINE, amplitude: 0.5, frequency: 2.0, phase: 0.3, offset: 1.0, delay: 0.1, ..Default::default() };
        m.initialize(0.0).unwrap();
        assert_eq!(m.out, [1.0 + 0.5 * 0.3f64.sin(), 0.0]);
        m.do_step(0.2, 0.05).unwrap();
        let s = sine(0.25, 0.5, 2.0, 0.3, 1.0, 0.1);
        assert_eq!(m.out, [s[0], s[1]]);
        m.kind = KIND_TABLE;
        m.n = 2;
        m.t[..2].copy_from_slice(&[0.0, 2.0]);
        m.y[..2].copy_from_slice(&[1.0, 3.0]);
        m.do_step(0.0, 0.5).unwrap();
        assert_eq!(m.out, [0.75 * 1.0 + 0.25 * 3.0, 1.0]);
        m.t[1] = -1.0;
        assert!(m.evaluate(0.0).unwrap_err().contains("t2 = -1 is before t1 = 0"));
        m.n = 0;
        assert!(m.evaluate(0.0).unwrap_err().contains("n = 0 is invalid"));
    }

    #[test]
    fn the_variable_table_names_every_sample() {
        let vars = SignalFmu::variables();
        assert_eq!(vars.len(), 9 + 2 * TABLE_CAPACITY + 2);
        assert!(vars.iter().any(|v| v.name == "t256") && vars.iter().any(|v| v.name == "y1"));
    }
}
