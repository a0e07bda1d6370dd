//! Time for node logic, injected: a [`Clock`] is the wall clock, or the simulation time that a
//! node with `use_sim_time` follows on `/clock` (fed by [`crate::RosNode`]), or a [`SimClock`]
//! that in-process training or a test advances itself. No DDS here.

use std::time::{SystemTime, UNIX_EPOCH};

use hockey_msgs::builtin_interfaces::Time;
use tokio::sync::watch;

/// A source of the current ROS time.
pub trait Clock: Send + Sync {
    /// The current time.
    fn now(&self) -> Time;
}

/// System time since the Unix epoch (ROS time without `use_sim_time`).
#[derive(Debug, Clone, Copy, Default)]
pub struct WallClock;

impl Clock for WallClock {
    fn now(&self) -> Time {
        let since_epoch = SystemTime::now()
            .duration_since(UNIX_EPOCH)
            .unwrap_or_default();
        let nanos = i64::try_from(since_epoch.as_nanos()).unwrap_or(i64::MAX);
        Time::from_nanos(nanos).unwrap_or(Time {
            sec: i32::MAX,
            nanosec: 999_999_999,
        })
    }
}

/// Simulation time: zero until the first [`SimClock::set`], then the last time set (as rclcpp's
/// time source, it follows `/clock` backwards too, e.g. after a simulator restart).
#[derive(Debug)]
pub struct SimClock {
    time: watch::Sender<Option<Time>>,
}

impl Default for SimClock {
    fn default() -> Self {
        Self::new()
    }
}

impl SimClock {
    /// A clock that has not started.
    pub fn new() -> Self {
        Self {
            time: watch::Sender::new(None),
        }
    }

    /// Sets the current time (a `/clock` message, or a simulation step).
    pub fn set(&self, time: Time) {
        self.time.send_replace(Some(time));
    }

    /// Whether any time has been set yet.
    pub fn started(&self) -> bool {
        self.time.borrow().is_some()
    }

    /// Waits until the clock reads `time` or later.
    pub async fn wait_until(&self, time: Time) {
        let mut rx = self.time.subscribe();
        // The sender lives in `self`, so the channel cannot close while we wait.
        let _ = rx.wait_for(|now| now.is_some_and(|now| now >= time)).await;
    }
}

impl Clock for SimClock {
    fn now(&self) -> Time {
        self.time.borrow().unwrap_or_default()
    }
}

#[cfg(test)]
mod tests {
    use std::sync::Arc;

    use super::*;

    #[test]
    fn wall_clock_is_after_2020() {
        assert!(WallClock.now().sec > 1_577_836_800);
    }

    #[test]
    fn sim_clock_starts_at_zero_and_follows_set() {
        let clock = SimClock::new();
        assert!(!clock.started());
        assert_eq!(clock.now(), Time::default());
        clock.set(Time { sec: 5, nanosec: 1 });
        assert!(clock.started());
        assert_eq!(clock.now(), Time { sec: 5, nanosec: 1 });
        clock.set(Time { sec: 1, nanosec: 0 });
        assert_eq!(clock.now(), Time { sec: 1, nanosec: 0 });
        let injected: Arc<dyn Clock> = Arc::new(clock);
        assert_eq!(injected.now().sec, 1);
    }

    #[tokio::test]
    async fn wait_until_returns_when_time_is_reached() {
        let clock = Arc::new(SimClock::new());
        let ticker = Arc::clone(&clock);
        let waiter = tokio::spawn(async move {
            clock.wait_until(Time { sec: 2, nanosec: 0 }).await;
            clock.now()
        });
        for sec in 0..=3 {
            tokio::task::yield_now().await;
            ticker.set(Time { sec, nanosec: 0 });
        }
        assert!(waiter.await.unwrap().sec >= 2);
    }
}
