//! ROS 2 bags: a rosbag2 directory with one MCAP file, as `ros2 bag record` (Jazzy, storage
//! `mcap`) writes it, so that `ros2 bag play`, Foxglove and the `rosbags` Python library read it.
//! Pure: no DDS; [`crate::recorder`] feeds it from subscriptions.
//!
//! Layout of `DIR/`:
//! - `DIR_0.mcap`: profile `ros2`; one schema per type (its name the ROS type, encoding
//!   `ros2msg`, data [`RosMessage::definition`], so that readers decode the project's own types
//!   without their `.msg` files); one channel per topic (message encoding `cdr`, metadata
//!   `offered_qos_profiles` and `topic_type_hash` as rosbag2's MCAP plugin writes them); chunks
//!   compressed with zstd, with chunk and message indexes and the summary; a `rosbag2` metadata
//!   record holding the metadata below.
//! - `metadata.yaml`: rosbag2's metadata, version 9 (Jazzy), written by [`BagWriter::finish`].
//!
//! Chunks are zstd-compressed, not uncompressed as rosbag2's default: every reader named above
//! decompresses zstd chunks (it is rosbag2's own `zstd_fast` preset), and depth images and joint
//! states shrink severalfold. The YAML is written by hand (a few fixed fields, strings quoted where
//! YAML needs it) rather than through a serde YAML crate: its layout follows yaml-cpp's output
//! line for line, and the crate parses YAML with an event-level parser only.
//!
//! Dropping a [`BagWriter`] without [`BagWriter::finish`] still finishes the MCAP and writes
//! `metadata.yaml`, logging failures, so an interrupted run leaves a complete bag. A killed
//! process leaves an MCAP without summary and no `metadata.yaml`; `mcap recover` or
//! `ros2 bag reindex` restore it.

use std::collections::BTreeMap;
use std::ffi::OsString;
use std::fs::{self, File};
use std::io::{self, BufWriter, Write};
use std::path::{Path, PathBuf};
use std::time::Duration;

use hockey_msgs::{RosMessage, cdr};
use mcap::records::{MessageHeader, Metadata};
use ros2_client::QosProfile;
use ros2_client::qos::{Durability, History, Liveliness, Reliability};

use crate::names::validate_full_name;

/// The rosbag2 metadata version of ROS 2 Jazzy (QoS policies as names, `ros_distro`).
pub const METADATA_VERSION: u32 = 9;
/// The distribution written to `metadata.yaml`, whose metadata version is [`METADATA_VERSION`].
pub const ROS_DISTRO: &str = "jazzy";

/// What rmw reports for an infinite duration (`RMW_DURATION_INFINITE`), and so what rosbag2
/// writes for a QoS profile without deadline, lifespan or lease.
const INFINITE: (u64, u32) = (9_223_372_036, 854_775_807);

/// Why a bag could not be written. Every message names the bag's path.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum BagError {
    /// [`BagWriter::create`] does not overwrite earlier recordings.
    #[error("{path}: the bag directory exists and is not empty")]
    DirectoryNotEmpty {
        /// The directory.
        path: PathBuf,
    },
    /// A directory whose name cannot name the bag's file.
    #[error("{path}: not usable as a bag directory: {reason}")]
    InvalidDirectory {
        /// The directory.
        path: PathBuf,
        /// Why.
        reason: &'static str,
    },
    /// Reading or writing a file failed.
    #[error("{path}: cannot {what}: {source}")]
    Io {
        /// The file or directory.
        path: PathBuf,
        /// What was being done, e.g. "create the bag directory".
        what: &'static str,
        /// The I/O error.
        #[source]
        source: io::Error,
    },
    /// The MCAP writer failed.
    #[error("{path}: {what}: {source}")]
    Mcap {
        /// The MCAP file.
        path: PathBuf,
        /// What was being done, e.g. "write a message on /clock".
        what: String,
        /// The MCAP error.
        #[source]
        source: mcap::McapError,
    },
    /// A write after the bag was finished (only possible for the [`crate::recorder`]'s
    /// shared writer).
    #[error("{path}: the bag is closed")]
    Closed {
        /// The MCAP file.
        path: PathBuf,
    },
    /// A topic name that is not an absolute ROS name.
    #[error("{path}: {source}")]
    InvalidTopic {
        /// The MCAP file.
        path: PathBuf,
        /// The name rule broken.
        #[source]
        source: ros_config::Error,
    },
    /// rosbag2 keeps one type and QoS per topic.
    #[error("{path}: topic {topic} is in the bag already")]
    DuplicateTopic {
        /// The MCAP file.
        path: PathBuf,
        /// The topic.
        topic: String,
    },
    /// A [`TopicId`] from another bag.
    #[error("{path}: no topic #{id} in this bag")]
    UnknownTopic {
        /// The MCAP file.
        path: PathBuf,
        /// The id's index.
        id: usize,
    },
    /// [`BagWriter::write`] with a type other than the topic's.
    #[error("{path}: topic {topic} records {recorded}, not {given}")]
    WrongType {
        /// The MCAP file.
        path: PathBuf,
        /// The topic.
        topic: String,
        /// The type the topic was added with.
        recorded: &'static str,
        /// The type given.
        given: &'static str,
    },
    /// A message that does not serialise, or raw bytes that are no CDR payload.
    #[error("{path}: message on {topic}: {source}")]
    Cdr {
        /// The MCAP file.
        path: PathBuf,
        /// The topic.
        topic: String,
        /// Why.
        #[source]
        source: cdr::CdrError,
    },
}

/// This module's result type.
pub type Result<T, E = BagError> = std::result::Result<T, E>;

/// A topic of one [`BagWriter`], from [`BagWriter::add_topic`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct TopicId(usize);

/// What a finished bag holds.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct BagSummary {
    /// The bag directory.
    pub dir: PathBuf,
    /// The MCAP file in it.
    pub mcap_path: PathBuf,
    /// Messages per topic, in the order the topics were added.
    pub topics: Vec<(String, u64)>,
    /// All messages.
    pub message_count: u64,
}

struct Topic {
    name: String,
    ros_type: &'static str,
    type_hash: &'static str,
    qos: QosProfile,
    channel_id: u16,
    message_count: u64,
}

/// Writes one rosbag2 directory with MCAP storage; see the [module docs](self).
pub struct BagWriter {
    dir: PathBuf,
    file_name: String,
    mcap_path: PathBuf,
    /// `None` once closed.
    mcap: Option<mcap::Writer<BufWriter<File>>>,
    topics: Vec<Topic>,
    /// Smallest and largest log time written, in ns since the epoch.
    time_span: Option<(u64, u64)>,
}

impl BagWriter {
    /// Creates `dir` (or takes it if it is empty) and opens `dir/<dir name>_0.mcap` in it.
    pub fn create(dir: &Path) -> Result<Self> {
        let io_error = |what| {
            move |source| BagError::Io {
                path: dir.to_owned(),
                what,
                source,
            }
        };
        match fs::read_dir(dir) {
            Ok(mut entries) => {
                if entries.next().is_some() {
                    return Err(BagError::DirectoryNotEmpty {
                        path: dir.to_owned(),
                    });
                }
            }
            Err(e) if e.kind() == io::ErrorKind::NotFound => {
                fs::create_dir_all(dir).map_err(io_error("create the bag directory"))?;
            }
            Err(e) => return Err(io_error("read the bag directory")(e)),
        }
        // Canonical, so that `.` or `run/..` still yield a name.
        let canonical = fs::canonicalize(dir).map_err(io_error("resolve the bag directory"))?;
        let invalid = |reason| BagError::InvalidDirectory {
            path: dir.to_owned(),
            reason,
        };
        let name = canonical
            .file_name()
            .ok_or_else(|| invalid("it has no name"))?
            .to_str()
            .ok_or_else(|| invalid("its name is not UTF-8, which metadata.yaml needs"))?;
        let file_name = format!("{name}_0.mcap");
        let mcap_path = dir.join(OsString::from(&file_name));
        let file = File::create_new(&mcap_path).map_err(|source| BagError::Io {
            path: mcap_path.clone(),
            what: "create the MCAP file",
            source,
        })?;
        let options = mcap::WriteOptions::new()
            .profile("ros2")
            .library(format!(
                "hockey-hireps ros_common {} ({})",
                env!("CARGO_PKG_VERSION"),
                mcap::LIBRARY_IDENTIFIER
            ))
            .compression(Some(mcap::Compression::Zstd));
        let mcap = options
            .create(BufWriter::new(file))
            .map_err(|source| BagError::Mcap {
                path: mcap_path.clone(),
                what: "start the MCAP file".into(),
                source,
            })?;
        Ok(Self {
            dir: dir.to_owned(),
            file_name,
            mcap_path,
            mcap: Some(mcap),
            topics: Vec::new(),
            time_span: None,
        })
    }

    /// The MCAP file being written.
    pub fn mcap_path(&self) -> &Path {
        &self.mcap_path
    }

    /// Adds topic `name` (absolute, e.g. `/joint_states`) of type `M`, offered with `qos`: the
    /// schema (once per type) and the channel.
    pub fn add_topic<M: RosMessage>(&mut self, name: &str, qos: &QosProfile) -> Result<TopicId> {
        validate_full_name(name).map_err(|source| BagError::InvalidTopic {
            path: self.mcap_path.clone(),
            source,
        })?;
        if self.topics.iter().any(|t| t.name == name) {
            return Err(BagError::DuplicateTopic {
                path: self.mcap_path.clone(),
                topic: name.to_owned(),
            });
        }
        let mcap_error = |what: String| {
            let path = self.mcap_path.clone();
            move |source| BagError::Mcap { path, what, source }
        };
        let mcap = self.mcap.as_mut().ok_or_else(|| closed(&self.mcap_path))?;
        let schema_id = mcap
            .add_schema(M::ROS_TYPE, "ros2msg", M::definition().as_bytes())
            .map_err(mcap_error(format!("add the schema of {}", M::ROS_TYPE)))?;
        let metadata = BTreeMap::from([
            ("offered_qos_profiles".to_owned(), qos_list(qos, 0)),
            ("topic_type_hash".to_owned(), M::TYPE_HASH.to_owned()),
        ]);
        let channel_id = mcap
            .add_channel(schema_id, name, "cdr", &metadata)
            .map_err(mcap_error(format!("add the channel of {name}")))?;
        self.topics.push(Topic {
            name: name.to_owned(),
            ros_type: M::ROS_TYPE,
            type_hash: M::TYPE_HASH,
            qos: qos.clone(),
            channel_id,
            message_count: 0,
        });
        Ok(TopicId(self.topics.len() - 1))
    }

    /// Writes `message` on `topic`, which must have been added with type `M`. Times are ns since
    /// the epoch: `log_time_ns` when it was received (what `ros2 bag play` replays by),
    /// `publish_time_ns` when it was sent.
    pub fn write<M: RosMessage>(
        &mut self,
        topic: TopicId,
        log_time_ns: u64,
        publish_time_ns: u64,
        message: &M,
    ) -> Result<()> {
        let entry = self
            .topics
            .get(topic.0)
            .ok_or_else(|| unknown_topic(&self.mcap_path, topic))?;
        if entry.ros_type != M::ROS_TYPE {
            return Err(BagError::WrongType {
                path: self.mcap_path.clone(),
                topic: entry.name.clone(),
                recorded: entry.ros_type,
                given: M::ROS_TYPE,
            });
        }
        let bytes = cdr::encode(message).map_err(|source| BagError::Cdr {
            path: self.mcap_path.clone(),
            topic: entry.name.clone(),
            source,
        })?;
        self.write_raw(topic, log_time_ns, publish_time_ns, &bytes)
    }

    /// Writes a CDR payload (encapsulation header included, as DDS delivers it) on `topic`.
    /// Only the header is checked: the bytes must be a message of the topic's type.
    pub fn write_raw(
        &mut self,
        topic: TopicId,
        log_time_ns: u64,
        publish_time_ns: u64,
        cdr_bytes: &[u8],
    ) -> Result<()> {
        let entry = self
            .topics
            .get(topic.0)
            .ok_or_else(|| unknown_topic(&self.mcap_path, topic))?;
        let header_error = match cdr_bytes {
            [0, 0 | 1, _, _, ..] => None,
            [a, b, _, _, ..] => Some(cdr::CdrError::UnsupportedEncapsulation([*a, *b])),
            short => Some(cdr::CdrError::TooShort(short.len())),
        };
        if let Some(source) = header_error {
            return Err(BagError::Cdr {
                path: self.mcap_path.clone(),
                topic: entry.name.clone(),
                source,
            });
        }
        let header = MessageHeader {
            channel_id: entry.channel_id,
            sequence: 0,
            log_time: log_time_ns,
            publish_time: publish_time_ns,
        };
        let mcap = self.mcap.as_mut().ok_or_else(|| closed(&self.mcap_path))?;
        mcap.write_to_known_channel(&header, cdr_bytes)
            .map_err(|source| BagError::Mcap {
                path: self.mcap_path.clone(),
                what: format!("write a message on {}", entry.name),
                source,
            })?;
        self.topics[topic.0].message_count += 1;
        self.time_span = Some(match self.time_span {
            None => (log_time_ns, log_time_ns),
            Some((start, end)) => (start.min(log_time_ns), end.max(log_time_ns)),
        });
        Ok(())
    }

    /// Finishes the MCAP (summary, indexes) and writes `metadata.yaml`.
    pub fn finish(mut self) -> Result<BagSummary> {
        self.close()
    }

    /// [`Self::finish`] for a writer that others share ([`crate::recorder`]); later writes
    /// fail with [`BagError::Closed`].
    pub(crate) fn close(&mut self) -> Result<BagSummary> {
        let mut mcap = self.mcap.take().ok_or_else(|| closed(&self.mcap_path))?;
        let mcap_error = |what: &str| {
            let path = self.mcap_path.clone();
            let what = what.to_owned();
            move |source| BagError::Mcap { path, what, source }
        };
        let io_error = |path: &Path, what| {
            let path = path.to_owned();
            move |source| BagError::Io { path, what, source }
        };
        let metadata = self.metadata_yaml();
        // rosbag2's MCAP plugin and rosbags embed the metadata too, for a bag without its yaml.
        let record = Metadata {
            name: "rosbag2".into(),
            metadata: BTreeMap::from([
                ("serialized_metadata".to_owned(), metadata.clone()),
                ("ROS_DISTRO".to_owned(), ROS_DISTRO.to_owned()),
            ]),
        };
        let finished = mcap
            .write_metadata(&record)
            .map_err(mcap_error("write the rosbag2 metadata record"))
            .and_then(|()| mcap.finish().map_err(mcap_error("finish the MCAP file")));
        // into_inner, not drop: dropping retries a failed finish, and BufWriter's drop would
        // swallow the last write error.
        let mut file = mcap.into_inner();
        finished?;
        file.flush()
            .map_err(io_error(&self.mcap_path, "write the MCAP file"))?;
        let metadata_path = self.dir.join("metadata.yaml");
        let mut text = String::from("rosbag2_bagfile_information:\n");
        for line in metadata.lines() {
            text.push_str("  ");
            text.push_str(line);
            text.push('\n');
        }
        crate::fs::write_durably(&metadata_path, text)
            .map_err(io_error(&metadata_path, "write"))?;
        Ok(BagSummary {
            dir: self.dir.clone(),
            mcap_path: self.mcap_path.clone(),
            topics: self
                .topics
                .iter()
                .map(|t| (t.name.clone(), t.message_count))
                .collect(),
            message_count: self.message_count(),
        })
    }

    fn message_count(&self) -> u64 {
        self.topics.iter().map(|t| t.message_count).sum()
    }

    /// rosbag2's `BagMetadata`, version 9, as yaml-cpp lays it out, without the
    /// `rosbag2_bagfile_information:` key around it (the form of the MCAP metadata record).
    fn metadata_yaml(&self) -> String {
        let (start, end) = self.time_span.unwrap_or((0, 0));
        let duration = end - start;
        let count = self.message_count();
        let file = yaml_scalar(&self.file_name);
        let mut y = format!(
            "version: {METADATA_VERSION}\nstorage_identifier: mcap\nduration:\n  nanoseconds: \
             {duration}\nstarting_time:\n  nanoseconds_since_epoch: {start}\nmessage_count: \
             {count}\n"
        );
        if self.topics.is_empty() {
            y.push_str("topics_with_message_count: []\n");
        } else {
            y.push_str("topics_with_message_count:\n");
        }
        for topic in &self.topics {
            y.push_str(&format!(
                "  - topic_metadata:\n      name: {}\n      type: {}\n      \
                 serialization_format: cdr\n      offered_qos_profiles:\n{}\n      \
                 type_description_hash: {}\n    message_count: {}\n",
                yaml_scalar(&topic.name),
                yaml_scalar(topic.ros_type),
                qos_list(&topic.qos, 8),
                yaml_scalar(topic.type_hash),
                topic.message_count,
            ));
        }
        y.push_str(&format!(
            "compression_format: \"\"\ncompression_mode: \"\"\nrelative_file_paths:\n  - {file}\n\
             files:\n  - path: {file}\n    starting_time:\n      nanoseconds_since_epoch: \
             {start}\n    duration:\n      nanoseconds: {duration}\n    message_count: {count}\n\
             custom_data: ~\nros_distro: {ROS_DISTRO}\n"
        ));
        y
    }
}

impl Drop for BagWriter {
    /// Leaves a complete bag behind even without [`BagWriter::finish`] (an error path, a panic).
    fn drop(&mut self) {
        if self.mcap.is_some()
            && let Err(e) = self.close()
        {
            log::warn!("bag not finished cleanly: {e}");
        }
    }
}

fn unknown_topic(path: &Path, id: TopicId) -> BagError {
    BagError::UnknownTopic {
        path: path.to_owned(),
        id: id.0,
    }
}

fn closed(path: &Path) -> BagError {
    BagError::Closed {
        path: path.to_owned(),
    }
}

/// `qos` as the one-element YAML list rosbag2 (Jazzy, metadata version 9) writes for the
/// `offered_qos_profiles` of a topic, every line indented by `indent`, no final newline. The
/// channel metadata of the MCAP holds it as text at indent 0; `metadata.yaml` nests it.
fn qos_list(qos: &QosProfile, indent: usize) -> String {
    let (history, depth) = match qos.history {
        History::KeepLast { depth } => ("keep_last", depth),
        History::KeepAll => ("keep_all", 0),
    };
    let reliability = match qos.reliability {
        Reliability::BestEffort => "best_effort",
        Reliability::Reliable { .. } => "reliable",
    };
    let durability = match qos.durability {
        Durability::Volatile => "volatile",
        Durability::TransientLocal => "transient_local",
    };
    let liveliness = match qos.liveliness {
        Liveliness::Automatic => "automatic",
        Liveliness::ManualByTopic => "manual_by_topic",
    };
    let time = |d: Option<Duration>| {
        let (sec, nsec) = d.map_or(INFINITE, |d| (d.as_secs(), d.subsec_nanos()));
        format!("\n    sec: {sec}\n    nsec: {nsec}")
    };
    let item = format!(
        "- history: {history}\n  depth: {depth}\n  reliability: {reliability}\n  durability: \
         {durability}\n  deadline:{}\n  lifespan:{}\n  liveliness: {liveliness}\n  \
         liveliness_lease_duration:{}\n  avoid_ros_namespace_conventions: false",
        time(qos.deadline),
        time(qos.lifespan),
        time(qos.liveliness_lease),
    );
    let pad = " ".repeat(indent);
    item.lines()
        .map(|line| format!("{pad}{line}"))
        .collect::<Vec<_>>()
        .join("\n")
}

/// `s` as a YAML scalar: plain where YAML reads it back as the same string (ROS names, types,
/// hashes), else double-quoted.
fn yaml_scalar(s: &str) -> String {
    let plain = s.starts_with(|c: char| c.is_ascii_alphabetic() || c == '/' || c == '_')
        && s.chars()
            .all(|c| c.is_ascii_alphanumeric() || matches!(c, '/' | '_' | '-' | '.'))
        && !matches!(
            s.to_ascii_lowercase().as_str(),
            "true" | "false" | "yes" | "no" | "on" | "off" | "null" | "y" | "n"
        );
    if plain {
        return s.to_owned();
    }
    let mut quoted = String::from("\"");
    for c in s.chars() {
        match c {
            '"' => quoted.push_str("\\\""),
            '\\' => quoted.push_str("\\\\"),
            c if c.is_control() => quoted.push_str(&format!("\\u{:04x}", u32::from(c))),
            c => quoted.push(c),
        }
    }
    quoted.push('"');
    quoted
}

#[cfg(test)]
mod tests {
    use hockey_msgs::rosgraph_msgs::Clock;
    use hockey_msgs::std_msgs::Header;

    use super::*;
    use crate::qos;

    fn temp_dir(name: &str) -> PathBuf {
        let dir =
            std::env::temp_dir().join(format!("ros_common-bag-{}-{name}", std::process::id()));
        let _ = fs::remove_dir_all(&dir);
        dir
    }

    #[test]
    fn qos_yaml_is_what_rosbag2_jazzy_writes() {
        let expected = "- history: keep_last\n  depth: 100\n  reliability: reliable\n  \
                        durability: transient_local\n  deadline:\n    sec: 9223372036\n    \
                        nsec: 854775807\n  lifespan:\n    sec: 9223372036\n    nsec: 854775807\n  \
                        liveliness: automatic\n  liveliness_lease_duration:\n    sec: \
                        9223372036\n    nsec: 854775807\n  avoid_ros_namespace_conventions: false";
        assert_eq!(qos_list(&qos::results(), 0), expected);
        let mut sensor = qos::sensor_data();
        sensor.deadline = Some(Duration::from_millis(1500));
        let text = qos_list(&sensor, 2);
        assert!(
            text.starts_with("  - history: keep_last\n    depth: 5\n"),
            "{text}"
        );
        assert!(text.contains("reliability: best_effort"), "{text}");
        assert!(
            text.contains("  deadline:\n      sec: 1\n      nsec: 500000000\n"),
            "{text}"
        );
    }

    #[test]
    fn scalars_are_quoted_where_yaml_needs_it() {
        assert_eq!(yaml_scalar("/joint_states"), "/joint_states");
        assert_eq!(yaml_scalar("run-3_0.mcap"), "run-3_0.mcap");
        assert_eq!(yaml_scalar("2024_0.mcap"), "\"2024_0.mcap\"");
        assert_eq!(yaml_scalar("a b: #c"), "\"a b: #c\"");
        assert_eq!(yaml_scalar("q\"\\\n"), "\"q\\\"\\\\\\u000a\"");
        assert_eq!(yaml_scalar("true"), "\"true\"");
        assert_eq!(yaml_scalar(""), "\"\"");
    }

    #[test]
    fn metadata_counts_and_times() -> anyhow::Result<()> {
        let dir = temp_dir("metadata");
        let mut bag = BagWriter::create(&dir)?;
        let clock = bag.add_topic::<Clock>("/clock", &qos::clock())?;
        let _empty = bag.add_topic::<Header>("/empty", &qos::reliable(10))?;
        bag.write(clock, 3_000, 2_999, &Clock::default())?;
        bag.write(clock, 1_000, 999, &Clock::default())?;
        let summary = bag.finish()?;
        assert_eq!(summary.message_count, 2);
        assert_eq!(
            summary.topics,
            [("/clock".to_owned(), 2), ("/empty".to_owned(), 0)]
        );
        let name = dir.file_name().and_then(|n| n.to_str()).unwrap_or_default();
        assert_eq!(summary.mcap_path, dir.join(format!("{name}_0.mcap")));
        let yaml = fs::read_to_string(dir.join("metadata.yaml"))?;
        for expected in [
            "rosbag2_bagfile_information:\n  version: 9\n  storage_identifier: mcap\n",
            "  duration:\n    nanoseconds: 2000\n  starting_time:\n    \
             nanoseconds_since_epoch: 1000\n  message_count: 2\n",
            "          - history: keep_last\n            depth: 1\n            \
             reliability: best_effort\n",
            &format!(
                "        type_description_hash: {}\n      message_count: 2\n",
                Clock::TYPE_HASH
            ),
            "  ros_distro: jazzy\n",
        ] {
            assert!(yaml.contains(expected), "{expected:?} not in:\n{yaml}");
        }
        fs::remove_dir_all(&dir)?;
        Ok(())
    }

    #[test]
    fn bad_input_is_an_error_naming_the_path() -> anyhow::Result<()> {
        let dir = temp_dir("errors");
        let mut bag = BagWriter::create(&dir)?;
        let path = bag.mcap_path().display().to_string();
        let e = bag.add_topic::<Clock>("clock", &qos::clock()).unwrap_err();
        assert!(e.to_string().starts_with(&path), "{e}");
        let clock = bag.add_topic::<Clock>("/clock", &qos::clock())?;
        let e = bag
            .add_topic::<Header>("/clock", &qos::clock())
            .unwrap_err();
        assert!(matches!(e, BagError::DuplicateTopic { .. }), "{e}");
        let e = bag.write(clock, 0, 0, &Header::default()).unwrap_err();
        assert!(
            e.to_string().contains("records rosgraph_msgs/msg/Clock"),
            "{e}"
        );
        let e = bag.write_raw(clock, 0, 0, &[0, 1]).unwrap_err();
        assert!(matches!(e, BagError::Cdr { .. }), "{e}");
        let e = bag.write_raw(TopicId(7), 0, 0, &[0, 1, 0, 0]).unwrap_err();
        assert!(matches!(e, BagError::UnknownTopic { id: 7, .. }), "{e}");
        drop(bag);
        // Dropped unfinished: still a complete bag, and the directory is not reused.
        assert!(dir.join("metadata.yaml").is_file());
        let e = BagWriter::create(&dir).err().map(|e| e.to_string());
        assert_eq!(
            e,
            Some(format!(
                "{}: the bag directory exists and is not empty",
                dir.display()
            ))
        );
        fs::remove_dir_all(&dir)?;
        Ok(())
    }
}
