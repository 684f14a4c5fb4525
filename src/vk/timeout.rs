//! Bounded device waits. A submission whose fence does not signal within its limit (a user's
//! BRDF that never leaves a loop) is abandoned: the driver's threads may still be running the
//! shader, and no Vulkan call can stop them, so from then on nothing the device may touch is
//! destroyed or freed (every Drop of this module's objects, and `PageVec`'s, leaks instead:
//! vkDeviceWaitIdle would hang, a freed buffer would crash the shader's threads) and the
//! process is expected to end (the CLI exits at once with status `TIMEOUT_EXIT`).
use super::error::GpuError;
pub use crate::base::abandon::is_abandoned;
use std::sync::Mutex;
use std::time::Duration;

/// The least a derived limit allows: covers device start-up noise and a loaded 2-core machine.
pub const BASE_SECONDS: f64 = 60.0;
/// Seconds allowed per unit of work (one item x one light x one term). lavapipe on the 2-core
/// reference machine takes 22-26 ns per unit (8K heavy.toml at f16: 6.7 M covered pixels x 8
/// lights x 3 terms in 3.6 s; 8K demo.toml at f64: 16.9 M x 2 x 2 in 1.7 s), so 1 us is
/// about 40 times that.
pub const SECONDS_PER_UNIT: f64 = 1e-6;
/// A term of user code (a BRDF Explorer file) counts as this many units: its cost is unknown.
pub const USER_TERM_UNITS: u64 = 10;
/// The exit status of a command whose device wait ran out (as timeout(1) has it).
pub const TIMEOUT_EXIT: i32 = 124;

/// How long one submission may take, and the user code it runs (for the message).
#[derive(Clone, Debug, PartialEq)]
pub struct WaitLimit {
    pub limit: Duration,
    /// `file:line` of each user function the submission runs.
    pub user_code: Vec<String>,
}

impl WaitLimit {
    /// `fixed` (the user's `--timeout`) where given, else BASE_SECONDS + units x
    /// SECONDS_PER_UNIT.
    pub fn for_work(units: u64, user_code: &[String], fixed: Option<Duration>) -> WaitLimit {
        let derived = || Duration::from_secs_f64((BASE_SECONDS + units as f64 * SECONDS_PER_UNIT).min(1e9));
        WaitLimit { limit: fixed.unwrap_or_else(derived), user_code: user_code.to_vec() }
    }

    /// The limit in nanoseconds, as vkWaitForFences takes it.
    pub(crate) fn nanos(&self) -> u64 {
        u64::try_from(self.limit.as_nanos()).unwrap_or(u64::MAX)
    }
}

/// The limit that ran out, for `abandoned()`.
static FIRST: Mutex<Option<WaitLimit>> = Mutex::new(None);

/// The timeout error of the wait that ran out, if one did: for callers that record errors
/// instead of returning them, and for the CLI, which must then exit without tearing down.
pub fn abandoned() -> Option<GpuError> {
    if !is_abandoned() {
        return None;
    }
    FIRST.lock().unwrap_or_else(|p| p.into_inner()).as_ref().map(timeout_error)
}

/// Records that `limit` ran out and returns its error.
pub(crate) fn abandon(limit: &WaitLimit) -> GpuError {
    let mut first = FIRST.lock().unwrap_or_else(|p| p.into_inner());
    first.get_or_insert_with(|| limit.clone());
    crate::base::abandon::set_abandoned();
    timeout_error(limit)
}

fn timeout_error(l: &WaitLimit) -> GpuError {
    GpuError::Timeout { seconds: l.limit.as_secs_f64(), user_code: l.user_code.clone() }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_derived_limit_grows_with_the_work_and_a_fixed_one_wins() {
        let small = WaitLimit::for_work(0, &[], None);
        assert_eq!(small.limit, Duration::from_secs_f64(BASE_SECONDS));
        // 8K heavy.toml: 6.7 M pixels x 8 lights x 3 terms.
        let heavy = WaitLimit::for_work(6_727_498 * 8 * 3, &[], None);
        assert!(heavy.limit.as_secs_f64() > BASE_SECONDS + 160.0, "{:?}", heavy.limit);
        let fixed = WaitLimit::for_work(u64::MAX, &["a.brdf:9".into()], Some(Duration::from_secs(2)));
        assert_eq!(fixed.limit, Duration::from_secs(2));
        assert_eq!(fixed.nanos(), 2_000_000_000);
        assert!(WaitLimit::for_work(u64::MAX, &[], None).nanos() < u64::MAX);
    }

    #[test]
    fn the_message_names_the_user_functions() {
        let e = GpuError::Timeout { seconds: 2.0, user_code: vec!["x/loop.brdf:9".into()] }.to_string();
        assert!(e.starts_with("the shader did not finish in 2 s"), "{e}");
        assert!(e.contains("x/loop.brdf:9"), "{e}");
    }
}
