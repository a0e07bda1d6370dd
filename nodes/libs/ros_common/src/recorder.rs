//! Records topics of the ROS graph into a [`BagWriter`]: what `ros2 bag record` does, for the
//! topics of a run (`hockey train --record DIR`).
//!
//! One tokio task per topic takes its samples, stamps them and sends the CDR bytes through one
//! bounded channel to a single writer task on tokio's blocking pool, which owns the file I/O. Log
//! time is the wall-clock receive time (as rosbag2 records, and what `ros2 bag play` replays
//! by); publish time is the sample's DDS source timestamp, or the receive time without one. A
//! full channel makes the topic tasks wait (the DDS history then decides what is kept), so a slow
//! disk costs samples the way it does for rosbag2, not unbounded memory.
//!
//! ```no_run
//! use hockey_msgs::rosgraph_msgs::Clock;
//! use ros_common::bag::BagWriter;
//! use ros_common::recorder::Recorder;
//! use ros_common::{RosNode, qos};
//!
//! # async fn run() -> anyhow::Result<()> {
//! let node = RosNode::builder("recorder").build()?;
//! let mut recorder = Recorder::new(node, BagWriter::create("runs/seed-7".as_ref())?)?;
//! recorder.record::<Clock>("/clock", &qos::clock())?;
//! // ... the run ...
//! let summary = recorder.finish().await?;
//! println!("{} messages in {}", summary.message_count, summary.dir.display());
//! # Ok(())
//! # }
//! ```

use std::collections::HashMap;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::{Arc, Mutex, PoisonError};
use std::time::{Duration, SystemTime, UNIX_EPOCH};

use futures::StreamExt;
use hockey_msgs::{RosMessage, cdr};
use ros2_client::QosProfile;
use tokio::sync::mpsc;
use tokio::task::JoinHandle;

use crate::RosNode;
use crate::bag::{BagError, BagSummary, BagWriter, TopicId};

/// Samples in flight between the topic tasks and the writer task.
const CHANNEL_CAPACITY: usize = 1024;
/// How often [`Recorder::wait_for`] looks at the counts.
const WAIT_POLL: Duration = Duration::from_millis(10);

/// Why recording failed.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum RecorderError {
    /// The subscription could not be created (name, type, DDS).
    #[error(transparent)]
    Node(#[from] crate::Error),
    /// The bag could not be written.
    #[error(transparent)]
    Bag(#[from] BagError),
    /// The writer task panicked or was cancelled.
    #[error("bag writer task failed: {0}")]
    WriterTask(#[source] tokio::task::JoinError),
}

/// One received sample on its way to the bag.
struct Sample {
    topic: TopicId,
    log_time_ns: u64,
    publish_time_ns: u64,
    bytes: Vec<u8>,
}

/// A topic task, aborted when dropped: a dropped [`Recorder`] must not leave subscriptions
/// running.
struct TopicTask(JoinHandle<()>);

impl Drop for TopicTask {
    fn drop(&mut self) {
        self.0.abort();
    }
}

/// Subscribes to topics with its own [`RosNode`] and writes what arrives into a bag; see the
/// [module docs](self). Dropped without [`Recorder::finish`], it stops its subscriptions and the
/// bag is closed in the background once the writer task has drained ([`BagWriter`]'s drop).
pub struct Recorder {
    // Drop order: the topic tasks first (they hold the subscriptions), then the node.
    topic_tasks: Vec<TopicTask>,
    sender: mpsc::Sender<Sample>,
    writer_task: JoinHandle<Result<(), BagError>>,
    bag: Arc<Mutex<BagWriter>>,
    written: Arc<AtomicU64>,
    /// Samples received per recorded topic (resolved name), written or not yet.
    received: HashMap<String, Arc<AtomicU64>>,
    node: RosNode,
}

impl Recorder {
    /// Starts the writer task of `bag` on the current tokio runtime; `node` is the recorder's
    /// own node.
    pub fn new(node: RosNode, bag: BagWriter) -> Result<Self, RecorderError> {
        let runtime = tokio::runtime::Handle::try_current()
            .map_err(|_| crate::Error::NoRuntime("Recorder::new"))?;
        let bag = Arc::new(Mutex::new(bag));
        let (sender, mut receiver) = mpsc::channel::<Sample>(CHANNEL_CAPACITY);
        let writer_bag = Arc::clone(&bag);
        let written = Arc::new(AtomicU64::new(0));
        let writer_count = Arc::clone(&written);
        let writer_task = runtime.spawn_blocking(move || {
            while let Some(sample) = receiver.blocking_recv() {
                let mut bag = writer_bag.lock().unwrap_or_else(PoisonError::into_inner);
                if let Err(e) = bag.write_raw(
                    sample.topic,
                    sample.log_time_ns,
                    sample.publish_time_ns,
                    &sample.bytes,
                ) {
                    log::error!("recording stopped: {e}");
                    return Err(e);
                }
                writer_count.fetch_add(1, Ordering::Relaxed);
            }
            Ok(())
        });
        Ok(Self {
            topic_tasks: Vec::new(),
            sender,
            writer_task,
            bag,
            written,
            received: HashMap::new(),
            node,
        })
    }

    /// Messages written to the bag so far, for progress reports.
    pub fn message_count(&self) -> u64 {
        self.written.load(Ordering::Relaxed)
    }

    /// Samples of `topic` (resolved and remapped by the node) received so far; 0 for a topic not
    /// recorded.
    pub fn received(&self, topic: &str) -> u64 {
        self.node
            .names()
            .resolve_topic(topic)
            .ok()
            .and_then(|resolved| self.received.get(&resolved))
            .map_or(0, |count| count.load(Ordering::Relaxed))
    }

    /// Waits until `count` samples of `topic` have been received, or `timeout` has passed;
    /// returns whether they were. Before [`Recorder::finish`], so that what another subscriber
    /// has already seen (the last result of a run) is in the bag too.
    pub async fn wait_for(&self, topic: &str, count: u64, timeout: Duration) -> bool {
        let deadline = tokio::time::Instant::now() + timeout;
        while self.received(topic) < count {
            if tokio::time::Instant::now() >= deadline {
                return false;
            }
            tokio::time::sleep(WAIT_POLL).await;
        }
        true
    }

    /// Records topic `topic` (resolved and remapped by the node) of type `M`, subscribing with
    /// `qos`; the bag stores `qos` as the topic's offered profile. Match the publishers' profile
    /// ([`crate::qos`]): a reliable subscription does not hear a best-effort publisher.
    pub fn record<M: RosMessage + Send + Sync + 'static>(
        &mut self,
        topic: &str,
        qos: &QosProfile,
    ) -> Result<(), RecorderError> {
        let resolved = self
            .node
            .names()
            .resolve_topic(topic)
            .map_err(crate::Error::from)?;
        let subscription = self.node.create_subscription::<M>(topic, qos)?;
        let id = self
            .bag
            .lock()
            .unwrap_or_else(PoisonError::into_inner)
            .add_topic::<M>(&resolved, qos)?;
        let sender = self.sender.clone();
        let received = Arc::clone(self.received.entry(resolved.clone()).or_default());
        self.topic_tasks.push(TopicTask(tokio::spawn(async move {
            let stream = subscription.async_stream();
            futures::pin_mut!(stream);
            while let Some(sample) = stream.next().await {
                let (message, info) = match sample {
                    Ok(sample) => sample,
                    Err(e) => {
                        log::warn!("recording {resolved}: {e:?}");
                        continue;
                    }
                };
                received.fetch_add(1, Ordering::Relaxed);
                let log_time_ns = now_ns();
                let publish_time_ns = info
                    .source_timestamp()
                    .and_then(|t| u64::try_from(t.to_nanos()).ok())
                    .unwrap_or(log_time_ns);
                let bytes = match cdr::encode(&message) {
                    Ok(bytes) => bytes,
                    Err(e) => {
                        log::warn!("recording {resolved}: {e}");
                        continue;
                    }
                };
                let sample = Sample {
                    topic: id,
                    log_time_ns,
                    publish_time_ns,
                    bytes,
                };
                if sender.send(sample).await.is_err() {
                    break; // The writer task stopped; finish() reports why.
                }
            }
        })));
        Ok(())
    }

    /// Stops the subscriptions, writes what was received, finishes the bag (`metadata.yaml`
    /// included) and shuts the node down.
    pub async fn finish(self) -> Result<BagSummary, RecorderError> {
        let Recorder {
            topic_tasks,
            sender,
            writer_task,
            bag,
            node,
            ..
        } = self;
        for task in &topic_tasks {
            task.0.abort();
        }
        for mut task in topic_tasks {
            // A cancelled task is the expected outcome; a panic there lost only its samples.
            if let Err(e) = (&mut task.0).await
                && e.is_panic()
            {
                log::error!("a recorder topic task panicked: {e}");
            }
        }
        drop(sender);
        let written = writer_task.await.map_err(RecorderError::WriterTask)?;
        node.shutdown().await;
        // Closed even after a failed write, so that what was written stays readable.
        let summary = bag.lock().unwrap_or_else(PoisonError::into_inner).close();
        written?;
        Ok(summary?)
    }
}

/// Wall-clock time in ns since the epoch (0 before 1970, which no recording is).
fn now_ns() -> u64 {
    SystemTime::now()
        .duration_since(UNIX_EPOCH)
        .map_or(0, |d| u64::try_from(d.as_nanos()).unwrap_or(u64::MAX))
}
