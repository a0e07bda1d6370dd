//! Dropping many subscriptions and publishers at once (what every node does when it shuts down)
//! reaches RustDDS's event loop for each of them: nothing is refused, nothing logged at ERROR.
//!
//! RustDDS 0.15.1 sent each removal over a queue of 4 with a 20 ms retry; while its event loop
//! was busy or not scheduled (here: sending large messages to a matched reader, with threads
//! keeping both cores busy; in CI: five nodes stopping at once at the end of `ros2 launch`),
//! removals were refused ("Cannot remove Reader ...: TrySendError::Full") and the endpoint stayed
//! in the loop. With upstream's queue this test failed 5 runs in 5 (1-5 of 400 refused); patch 6
//! of `vendor/README.md` makes the queue unbounded.
//!
//! Opens DDS participants: `#[ignore]`d, run inside a loopback-only network namespace
//! (`tests/run_in_netns.sh`, `scripts/test.sh`). A test binary of its own, for its logger.

use std::sync::Mutex;
use std::time::Duration;

use hockey_msgs::geometry_msgs::PointStamped;
use hockey_msgs::sensor_msgs::Image;
use ros_common::{RosNode, qos};

const DOMAIN: u16 = 88;
const ENDPOINTS: usize = 200;

/// The DDS crates' records at WARN and above.
static SEEN: Mutex<Vec<String>> = Mutex::new(Vec::new());

struct Capture;

impl log::Log for Capture {
    fn enabled(&self, metadata: &log::Metadata) -> bool {
        metadata.level() <= log::Level::Warn
    }

    fn log(&self, record: &log::Record) {
        if self.enabled(record.metadata()) && record.target().starts_with("rustdds") {
            let line = format!(
                "[{}] {}: {}",
                record.level(),
                record.target(),
                record.args()
            );
            SEEN.lock().expect("log").push(line);
        }
    }

    fn flush(&self) {}
}

fn removal_errors() -> Vec<String> {
    SEEN.lock()
        .expect("log")
        .iter()
        .filter(|l| l.contains("Cannot remove") || l.contains("nonexistent"))
        .cloned()
        .collect()
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
#[ignore = "opens DDS participants: run only in a loopback-only netns (tests/run_in_netns.sh)"]
async fn every_endpoint_removal_reaches_the_event_loop() -> anyhow::Result<()> {
    ros_common::assert_loopback_only_network();
    log::set_logger(&Capture).expect("the only logger of this test binary");
    log::set_max_level(log::LevelFilter::Warn);

    let mut node = RosNode::builder("many_endpoints")
        .domain_id(DOMAIN)
        .build()?;
    let mut peer = RosNode::builder("image_reader").domain_id(DOMAIN).build()?;
    // Made in groups: RustDDS's queue of new readers holds 100.
    let mut readers = Vec::new();
    let mut writers = Vec::new();
    for i in 0..ENDPOINTS {
        let topic = format!("/removal/r{i}");
        readers.push(node.create_subscription::<PointStamped>(&topic, &qos::commands())?);
        let topic = format!("/removal/w{i}");
        writers.push(node.create_publisher::<PointStamped>(&topic, &qos::commands())?);
        if i % 25 == 24 {
            tokio::time::sleep(Duration::from_millis(50)).await;
        }
    }
    // A reliable writer with a matched reader in another participant, to keep the node's event
    // loop busy sending while the endpoints go.
    let images = node.create_publisher::<Image>("/removal/image", &qos::commands())?;
    let _image_reader = peer.create_subscription::<Image>("/removal/image", &qos::commands())?;
    tokio::time::timeout(Duration::from_secs(20), async {
        while !images.has_matched_subscription() {
            tokio::time::sleep(Duration::from_millis(50)).await;
        }
    })
    .await
    .map_err(|_| anyhow::anyhow!("the image reader did not match within 20 s"))?;
    let big = Image {
        height: 2000,
        width: 2000,
        encoding: "mono16".into(),
        step: 4000,
        data: vec![7; 8_000_000],
        ..Image::default()
    };
    for _ in 0..3 {
        images.publish(big.clone())?;
    }
    // And threads that keep both cores busy, as the other nodes and tests of a run do.
    let busy = std::sync::Arc::new(std::sync::atomic::AtomicBool::new(true));
    let hogs: Vec<_> = (0..4)
        .map(|_| {
            let busy = busy.clone();
            std::thread::spawn(move || {
                while busy.load(std::sync::atomic::Ordering::Relaxed) {
                    std::hint::spin_loop();
                }
            })
        })
        .collect();
    drop(readers);
    drop(writers);
    busy.store(false, std::sync::atomic::Ordering::Relaxed);
    for hog in hogs {
        hog.join().expect("hog");
    }
    // The event loop applies the removals when it next drains its queues.
    tokio::time::sleep(Duration::from_millis(500)).await;
    let errors = removal_errors();
    assert!(
        errors.is_empty(),
        "{} of {} removals refused:\n{}",
        errors.len(),
        2 * ENDPOINTS,
        errors.join("\n")
    );
    node.shutdown().await;
    peer.shutdown().await;
    Ok(())
}
