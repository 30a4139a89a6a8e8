//! QSRlib's QTC state chains: collapsing repeated states and validating transitions
//! against the conceptual neighbourhood, exactly as QSRlib 0.4.1 does.
//!
//! A state is 2 components (QTC_B) or 4 (QTC_C, and QTC_BC where a far state has no
//! q4, q5: they are [`NONE`], QSRlib's NaN).

/// QSRlib's NaN: a component that is not defined (q4, q5 of a far QTC_BC state).
pub const NONE: i8 = i8::MIN;

/// One state: `len` components in `c`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct State {
    pub c: [i8; 4],
    pub len: usize,
}

impl State {
    pub fn b(q1: i8, q2: i8) -> Self {
        State {
            c: [q1, q2, NONE, NONE],
            len: 2,
        }
    }

    pub fn c(c: [i8; 4]) -> Self {
        State { c, len: 4 }
    }

    fn comps(&self) -> &[i8] {
        &self.c[..self.len]
    }

    /// QSRlib's text: "q1,q2" or "q1,q2,q4,q5"; a state whose q4 is undefined prints as
    /// QTC_B.
    pub fn label(&self) -> String {
        let n = if self.len == 4 && self.c[2] == NONE {
            2
        } else {
            self.len
        };
        crate::qsr::qtc::format(&self.c[..n])
    }
}

/// Drops every state equal to the one before it (undefined equals undefined).
pub fn collapse(states: &[State]) -> Vec<State> {
    let mut out: Vec<State> = Vec::with_capacity(states.len());
    for s in states {
        if out.last() != Some(s) {
            out.push(*s);
        }
    }
    out
}

/// Inserts an intermediate state before each transition the conceptual neighbourhood
/// forbids: components jumping − ↔ + pass through 0, and of two components where one
/// leaves 0 and the other enters it, both become 0. Pairs with an undefined component
/// are not checked (QSRlib's NaN arithmetic).
pub fn validate(states: &[State]) -> Vec<State> {
    let Some(first) = states.first() else {
        return Vec::new();
    };
    let mut out = Vec::with_capacity(states.len() * 2);
    out.push(*first);
    for i in 1..states.len() {
        let prev = states[i - 1];
        let cur = states[i];
        let mut ins = cur;
        let n = cur.len;
        for j in 0..n {
            let (p, x) = (prev.c[j], ins.c[j]);
            if p != NONE && x != NONE && (p - x).abs() > 1 {
                ins.c[j] = 0;
            }
        }
        for j1 in 0..n.saturating_sub(1) {
            for j2 in j1 + 1..n {
                let (p1, p2, x1, x2) = (prev.c[j1], prev.c[j2], ins.c[j1], ins.c[j2]);
                if [p1, p2, x1, x2].contains(&NONE) {
                    continue;
                }
                if p1.abs() + p2.abs() == 1 && x1.abs() + x2.abs() == 1 {
                    let max_diff = (p1 - x1).abs().max((p2 - x2).abs());
                    if max_diff > 0 && (p1 - x1) + (p2 - x2) != 1 {
                        ins.c[j1] = 0;
                        ins.c[j2] = 0;
                    }
                }
            }
        }
        if ins.comps() != cur.comps() {
            out.push(ins);
        }
        out.push(cur);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn collapse_and_validate() {
        let s = [
            State::b(-1, 0),
            State::b(-1, 0),
            State::b(1, 0),
            State::b(0, 1),
        ];
        let c = collapse(&s);
        assert_eq!(c, vec![State::b(-1, 0), State::b(1, 0), State::b(0, 1)]);
        let v = validate(&c);
        // −,0 → +,0 passes through 0,0; +,0 → 0,+ (one enters 0, one leaves) too.
        assert_eq!(
            v,
            vec![
                State::b(-1, 0),
                State::b(0, 0),
                State::b(1, 0),
                State::b(0, 0),
                State::b(0, 1)
            ]
        );
        let far = State {
            c: [0, -1, NONE, NONE],
            len: 4,
        };
        assert_eq!(far.label(), "0,-");
        assert_eq!(State::c([0, -1, 0, 1]).label(), "0,-,0,+");
        assert!(validate(&[]).is_empty());
    }
}
