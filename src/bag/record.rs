//! The recorder: subscribes to topics of a live ROS 2 graph with raw
//! (still serialised) DDS readers and writes every sample into a
//! [`Rosbag2Writer`] with its receive time.
//!
//! Raw readers keep the bytes exactly as the publisher sent them, so any
//! type with a known schema is recorded without Rust structs. Topics are
//! picked up as discovery reports them (so `--all` also gets late joiners);
//! a topic whose type has no schema in the registry is reported and skipped.
//! Stopping (Ctrl-C, duration) drains what was received, then finishes the
//! MCAP file (summary, index) and writes `metadata.yaml`.

use std::collections::{BTreeMap, BTreeSet};
use std::future::Future;
use std::path::PathBuf;
use std::time::{Duration, SystemTime, UNIX_EPOCH};

use futures::StreamExt;
use rustdds::no_key::{Decode, DefaultDecoder, DeserializerAdapter};
use rustdds::policy;
use rustdds::{
    DomainParticipant, QosPolicies, QosPolicyBuilder, RepresentationIdentifier, TopicKind,
};
use tokio::sync::mpsc;

use super::cdr::trim_padding;
use super::msgdef::parse_schema;
use super::qos::{Durability, History, OfferedQos, Reliability};
use super::topics::{
    Selection, dds_topic_from_ros, recording_qos, ros_topic_from_dds, ros_type_from_dds,
};
use super::{BagError, BagSummary, Rosbag2Writer, SchemaRegistry, TopicId, TopicInfo};
use crate::ros::creation;

/// A sample as it came off the wire: encapsulation header and CDR body.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct RawSample(pub Vec<u8>);

/// RustDDS adapter that keeps samples serialised.
pub struct RawAdapter;

/// The decoder of [`RawAdapter`]: puts the encapsulation header back.
#[derive(Debug, Clone, Copy)]
pub struct RawDecoder;

/// Never produced: copying bytes cannot fail.
#[derive(Debug, thiserror::Error)]
#[error("raw sample error")]
pub struct RawError;

const RAW_ENCODINGS: [RepresentationIdentifier; 2] = [
    RepresentationIdentifier::CDR_LE,
    RepresentationIdentifier::CDR_BE,
];

impl DeserializerAdapter<RawSample> for RawAdapter {
    type Error = RawError;
    type Decoded = RawSample;

    fn supported_encodings() -> &'static [RepresentationIdentifier] {
        &RAW_ENCODINGS
    }

    fn transform_decoded(decoded: RawSample) -> RawSample {
        decoded
    }
}

impl DefaultDecoder<RawSample> for RawAdapter {
    type Decoder = RawDecoder;
    const DECODER: RawDecoder = RawDecoder;
}

impl<'de> Decode<'de, RawSample> for RawDecoder {
    type Error = RawError;

    fn decode_bytes(
        self,
        input_bytes: &'de [u8],
        encoding: RepresentationIdentifier,
    ) -> Result<RawSample, RawError> {
        // RustDDS hands over the body; rosbag2 stores the whole sample with
        // its 4-byte encapsulation header (options zero in XCDR1).
        let mut bytes = Vec::with_capacity(input_bytes.len().saturating_add(4));
        bytes.extend_from_slice(&encoding.to_bytes());
        bytes.extend_from_slice(&[0, 0]);
        bytes.extend_from_slice(input_bytes);
        Ok(RawSample(bytes))
    }
}

/// What to record and where.
#[derive(Debug, Clone)]
pub struct RecordOptions {
    /// Bag folder to create.
    pub output: PathBuf,
    /// Topics.
    pub selection: Selection,
    /// Stop after this long (None: until the stop future resolves).
    pub duration: Option<Duration>,
    /// Types recordable (the project's known types by default).
    pub registry: SchemaRegistry,
}

/// Live progress, reported about once a second.
#[derive(Debug, Clone, PartialEq)]
pub struct RecordingProgress {
    /// Seconds since recording started.
    pub elapsed_s: f64,
    /// Messages per topic so far.
    pub per_topic: BTreeMap<String, u64>,
    /// Topics seen but not recorded, with the reason.
    pub skipped: BTreeMap<String, String>,
}

/// Errors of recording.
#[derive(Debug, thiserror::Error)]
pub enum RecordError {
    /// Writing the bag failed.
    #[error(transparent)]
    Bag(#[from] BagError),
    /// DDS refused to create a reader.
    #[error("DDS: {0}")]
    Dds(String),
}

fn dds_qos(q: &OfferedQos) -> QosPolicies {
    let reliability = match q.reliability {
        Reliability::BestEffort => policy::Reliability::BestEffort,
        _ => policy::Reliability::Reliable {
            max_blocking_time: rustdds::Duration::ZERO,
        },
    };
    let durability = match q.durability {
        Durability::TransientLocal => policy::Durability::TransientLocal,
        _ => policy::Durability::Volatile,
    };
    QosPolicyBuilder::new()
        .reliability(reliability)
        .durability(durability)
        .history(policy::History::KeepLast { depth: 1000 })
        .build()
}

fn offered_from(
    reliability: Option<policy::Reliability>,
    durability: Option<policy::Durability>,
) -> OfferedQos {
    let reliability = reliability.map(|r| match r {
        policy::Reliability::BestEffort => Reliability::BestEffort,
        policy::Reliability::Reliable { .. } => Reliability::Reliable,
    });
    let durability = durability.map(|d| match d {
        policy::Durability::TransientLocal
        | policy::Durability::Transient
        | policy::Durability::Persistent => Durability::TransientLocal,
        policy::Durability::Volatile => Durability::Volatile,
    });
    recording_qos(reliability, durability)
}

fn now_ns() -> u64 {
    SystemTime::now()
        .duration_since(UNIX_EPOCH)
        .map(|d| u64::try_from(d.as_nanos()).unwrap_or(u64::MAX))
        .unwrap_or(0)
}

/// Records from `participant` until `stop` resolves or the duration ends;
/// `progress` is called about once a second. Returns the finished bag.
pub async fn record(
    participant: DomainParticipant,
    options: RecordOptions,
    stop: impl Future<Output = ()>,
    mut progress: impl FnMut(&RecordingProgress),
) -> Result<BagSummary, RecordError> {
    let mut writer = Rosbag2Writer::create(&options.output)?;
    let subscriber =
        creation::one_at_a_time(|| participant.create_subscriber(&QosPolicyBuilder::new().build()))
            .map_err(|e| RecordError::Dds(format!("{e:?}")))?;
    let (tx, mut rx) = mpsc::unbounded_channel::<(TopicId, Vec<u8>, u64)>();
    let mut tasks = Vec::new();
    let mut subscribed: BTreeSet<String> = BTreeSet::new();
    let mut skipped: BTreeMap<String, String> = BTreeMap::new();
    let mut names: BTreeMap<TopicId, String> = BTreeMap::new();
    let started = tokio::time::Instant::now();
    let deadline = options.duration.map(|d| started + d);
    let mut tick = tokio::time::interval(Duration::from_millis(250));
    let mut ticks: u32 = 0;
    tokio::pin!(stop);
    loop {
        tokio::select! {
            () = &mut stop => break,
            () = async {
                match deadline {
                    Some(d) => tokio::time::sleep_until(d).await,
                    None => std::future::pending().await,
                }
            } => break,
            Some((id, bytes, t)) = rx.recv() => writer.write(id, &bytes, t)?,
            _ = tick.tick() => {
                for discovered in participant.discovered_topics() {
                    let data = &discovered.topic_data;
                    let Some(ros_topic) = ros_topic_from_dds(&data.name) else { continue };
                    if subscribed.contains(&ros_topic) || !options.selection.wants(&ros_topic) {
                        continue;
                    }
                    let Some(ros_type) = ros_type_from_dds(&data.type_name) else {
                        skipped.insert(ros_topic, format!("not a message type: {}", data.type_name));
                        continue;
                    };
                    let Ok(schema_text) = options.registry.schema_text(&ros_type) else {
                        skipped.insert(ros_topic, format!("no schema for {ros_type}"));
                        continue;
                    };
                    let schema = parse_schema(&ros_type, &schema_text)?;
                    let qos = offered_from(data.reliability, data.durability);
                    let id = writer.add_topic(TopicInfo {
                        name: ros_topic.clone(),
                        type_name: ros_type,
                        schema_text,
                        offered_qos: vec![OfferedQos { history: History::KeepLast, depth: qos.depth, ..qos }],
                    })?;
                    // Under the process's creation lock (RustDDS 0.15.1 security
                    // deadlock, `ros::creation`).
                    let reader = creation::one_at_a_time(|| {
                        let topic = participant
                            .create_topic(
                                dds_topic_from_ros(&ros_topic),
                                data.type_name.clone(),
                                &dds_qos(&qos),
                                TopicKind::NoKey,
                            )
                            .map_err(|e| RecordError::Dds(format!("{e:?}")))?;
                        subscriber
                            .create_simple_datareader_no_key::<RawSample, RawAdapter>(
                                &topic,
                                Some(dds_qos(&qos)),
                            )
                            .map_err(|e| RecordError::Dds(format!("{e:?}")))
                    })?;
                    let tx = tx.clone();
                    tasks.push(tokio::spawn(async move {
                        let stream = reader.as_async_stream();
                        futures::pin_mut!(stream);
                        while let Some(sample) = stream.next().await {
                            // A sample that failed to arrive whole is dropped
                            // by DDS; nothing to record for it.
                            let Ok(change) = sample else { continue };
                            let t = now_ns();
                            let raw = change.into_value().0;
                            // Stored as rclpy would serialise it (no RustDDS
                            // payload padding), so bags compare byte for byte.
                            let trimmed = trim_padding(&schema, &raw).to_vec();
                            if tx.send((id, trimmed, t)).is_err() {
                                break;
                            }
                        }
                    }));
                    skipped.remove(&ros_topic);
                    names.insert(id, ros_topic.clone());
                    subscribed.insert(ros_topic);
                }
                ticks = ticks.wrapping_add(1);
                if ticks.is_multiple_of(4) {
                    writer.flush()?;
                    progress(&RecordingProgress {
                        elapsed_s: started.elapsed().as_secs_f64(),
                        per_topic: names.iter().map(|(id, n)| (n.clone(), writer.message_count(*id))).collect(),
                        skipped: skipped.clone(),
                    });
                }
            }
        }
    }
    for task in &tasks {
        task.abort();
    }
    drop(tx);
    // Whatever the readers had already handed over is still written.
    while let Ok((id, bytes, t)) = rx.try_recv() {
        writer.write(id, &bytes, t)?;
    }
    progress(&RecordingProgress {
        elapsed_s: started.elapsed().as_secs_f64(),
        per_topic: names
            .iter()
            .map(|(id, n)| (n.clone(), writer.message_count(*id)))
            .collect(),
        skipped,
    });
    Ok(writer.finish()?)
}
