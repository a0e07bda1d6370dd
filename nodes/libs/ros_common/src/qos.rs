//! The QoS profiles of the project, defined once. ros2-client's own defaults differ from
//! rclcpp's (its subscription default is best-effort keep-last 1), so every topic names one of
//! these on purpose. DDS matching rules that decide the choice (RustDDS follows them): a reliable
//! reader does not match a best-effort writer, and a transient-local reader does not match a
//! volatile writer; the other combinations match.
//!
//! | topic | profile | why |
//! |---|---|---|
//! | `/clock` | [`clock()`] | rclcpp's `ClockQoS`; each tick supersedes the last |
//! | `/joint_states` | publish [`reliable`]`(10)`, subscribe [`sensor_data()`] | robot_state_publisher and joint_state_broadcaster use reliable; a best-effort reader matches either writer and only the newest state matters |
//! | arm driver topic (`/joint_trajectory_controller/joint_trajectory`) | [`reliable`]`(10)` | what joint_trajectory_controller subscribes with; never transient-local on a motion command: a restarted controller would replay a stale trajectory. Wait until the controller has matched before the first send |
//! | `depth/image_raw`, `depth/camera_info`, ground-truth puck poses | [`sensor_data()`] | high-rate streams: a late frame is worthless, so no retransmission; matches best-effort and reliable drivers |
//! | puck state from the tracker | [`reliable`]`(10)` | the episode loop decides on it (at rest, zone): no sample may be dropped |
//! | strike and episode results, learner and executor status | [`results()`] | like commands, but a burst must not overwrite a result the reader has not taken yet, and a late reader gets the recent history |
//! | primitive parameters, decision requests, node status | [`commands()`] | one message per decision; the first volatile sample after matching was seen lost with ros2-client (docs/dds-notes.md), transient-local re-sends the last one to a reader that matches late. Use it on both sides, and carry the step/episode index so a repeat is recognisable |
//! | the executor's safety stop (subscribed) | [`safety_stop()`] | must match whatever an e-stop node publishes with (volatile, as `ros2 topic pub` and most e-stop nodes do, or transient-local; reliable or best-effort): only a best-effort volatile reader matches all four. It stays engaged across restarts by a latch file, not by durability |

use ros2_client::QosProfile;
use ros2_client::qos::{Durability, History};

/// Best-effort, volatile, keep-last 5: rmw's `qos_profile_sensor_data`.
pub const fn sensor_data() -> QosProfile {
    QosProfile::subscription_default().history(History::KeepLast { depth: 5 })
}

/// Reliable, volatile, keep-last `depth` (rclcpp's default is `depth` 10); a full send window
/// makes `publish` wait up to 100 ms.
pub const fn reliable(depth: usize) -> QosProfile {
    QosProfile::publisher_default().history(History::KeepLast { depth })
}

/// Reliable, transient-local, keep-last 1: the latest command or result reaches a reader even if
/// it matches after the sample was written.
pub const fn commands() -> QosProfile {
    reliable(1).durability(Durability::TransientLocal)
}

/// Reliable, transient-local, keep-last 100: per-episode results and statuses. A reader that
/// matches late (a restarted learner, a recorder) still gets the recent history, and a burst of
/// results is not overwritten before the reader takes it.
pub const fn results() -> QosProfile {
    reliable(RESULTS_DEPTH).durability(Durability::TransientLocal)
}

/// The history depth of [`results()`].
pub const RESULTS_DEPTH: usize = 100;

/// Best-effort, volatile, keep-last 10: a reader that every writer matches, whatever its
/// reliability and durability (a reliable writer still sends each sample once to it), for the
/// safety stop. It gets no history: what must outlive a restart is kept by the node.
pub const fn safety_stop() -> QosProfile {
    QosProfile::subscription_default().history(History::KeepLast { depth: 10 })
}

/// Best-effort, volatile, keep-last 1: rclcpp's `ClockQoS`, for `/clock`.
pub const fn clock() -> QosProfile {
    QosProfile::subscription_default()
}

#[cfg(test)]
mod tests {
    use ros2_client::qos::{Reliability, WhenFull};

    use super::*;

    #[test]
    fn profiles_are_what_their_docs_say() {
        let s = sensor_data();
        assert_eq!(s.reliability, Reliability::BestEffort);
        assert_eq!(s.durability, Durability::Volatile);
        assert_eq!(s.history, History::KeepLast { depth: 5 });
        let r = reliable(10);
        assert_eq!(
            r.reliability,
            Reliability::Reliable {
                when_full: WhenFull::DEFAULT
            }
        );
        assert_eq!(r.durability, Durability::Volatile);
        assert_eq!(r.history, History::KeepLast { depth: 10 });
        let c = commands();
        assert!(matches!(c.reliability, Reliability::Reliable { .. }));
        assert_eq!(c.durability, Durability::TransientLocal);
        assert_eq!(c.history, History::KeepLast { depth: 1 });
        let h = results();
        assert_eq!(h.durability, Durability::TransientLocal);
        assert_eq!(h.history, History::KeepLast { depth: 100 });
        let e = safety_stop();
        assert_eq!(e.reliability, Reliability::BestEffort);
        assert_eq!(e.durability, Durability::Volatile);
        let k = clock();
        assert_eq!(k.reliability, Reliability::BestEffort);
        assert_eq!(k.history, History::KeepLast { depth: 1 });
    }
}
