//! The behavior clock's reading of the servers' time stamps: a missed cycle told from a stamp
//! that crossed a 0.01 s step.

/// Tells cycles the server stepped without us from the quantisation and drift of its time
/// stamps.
///
/// Stamps have 0.01 s steps, a cycle is 2 of them. The residual r = stamp − first stamp −
/// 2 · cycles counted (in 0.01 s) of an on-time perception stays within two neighbouring values
/// {lo, lo + 1}: rcssservermj truncates, so where the true time's fraction of 0.01 s is near 0
/// its stamps alternate between the two. And the window moves: SimSpark's clock gains 0.01 s
/// about every 512 cycles (measured), so r steps up by 1 for good. n missed cycles add 2n.
///
/// So r two or more above the window is a miss, and one above it moves the window up (a drift,
/// never a miss). One case is ambiguous at first: from the window's lower value, a miss lands
/// one above the window too. It shows later, when r climbs one more soon after (within
/// [`StampClock::DRIFT_CYCLES`]): no clock drifts that fast, so the first step was a miss, which
/// is counted then.
#[derive(Clone, Copy, Debug, Default)]
pub(super) struct StampClock {
    /// The first stamp (0.01 s units) and the window of on-time residuals.
    first: Option<i64>,
    lo: i64,
    hi: i64,
    /// When the window last moved up (cycles counted then), and where it was before.
    moved: Option<(u64, i64)>,
}

impl StampClock {
    /// Fewer cycles than this between two upward steps of the residual cannot both be drift.
    pub(super) const DRIFT_CYCLES: u64 = 128;

    pub(super) fn started(&self) -> bool {
        self.first.is_some()
    }

    /// How many cycles were missed before the perception stamped `now` (s), given the cycles
    /// counted before it (ticks, missed and malformed ones).
    pub(super) fn behind(&mut self, now: f64, counted: u64) -> u64 {
        if !now.is_finite() || now.abs() > 1e12 {
            return 0;
        }
        let c = (now * 100.0).round() as i64;
        let Some(first) = self.first else {
            self.first = Some(c);
            return 0;
        };
        let r = c - first - 2 * counted as i64;
        let ahead = r - self.hi;
        if ahead >= 2 {
            // Whole cycles missed; an odd remainder is one step up, handled as below.
            let missed = ahead / 2;
            self.step(r - 2 * missed, counted);
            return missed as u64;
        }
        if ahead == 1 {
            if let Some((_, lo)) = self.moved.filter(|&(at, _)| counted - at < Self::DRIFT_CYCLES) {
                // The window moved up a moment ago and would move again: that first step was a
                // cycle missed from the window's lower value, counted now.
                self.moved = None;
                self.lo = lo;
                self.hi = lo + 1;
                return 1;
            }
        }
        self.step(r, counted);
        0
    }

    /// Takes an on-time residual `r` into the window, widening it to two values or moving it.
    pub(super) fn step(&mut self, r: i64, counted: u64) {
        if r > self.hi {
            if self.hi > self.lo {
                self.moved = Some((counted, self.lo));
                self.lo = self.hi;
            }
            self.hi = r;
        } else if r < self.lo {
            if self.hi > self.lo {
                self.hi = self.lo;
            }
            self.lo = r;
        }
    }
}
