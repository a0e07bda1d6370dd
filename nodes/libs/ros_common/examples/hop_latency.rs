//! The cost of one DDS hop between two processes on this machine: the floor under every
//! message chain of the node set (scripts/bench.sh reports it beside the training run).
//!
//! `hop_latency echo` answers every PointStamped on `/hop/ping` on `/hop/pong`;
//! `hop_latency ping [ROUNDS]` sends one ping at a time, waits for its pong and prints the
//! round trip's median and p99 and half the median as the one-way hop. Both with the node
//! set's reliable QoS, through the same reader path (`ros_common::next_sample`). Run both in one
//! loopback-only network namespace (DDS discovery multicasts; see the project README).

use std::time::{Duration, Instant};

use anyhow::{Context, bail};
use hockey_msgs::geometry_msgs::PointStamped;
use ros_common::{RosNode, next_sample, qos};

const PING: &str = "/hop/ping";
const PONG: &str = "/hop/pong";
/// How long the pinger waits for the echo to be discovered and to answer the first ping.
const DISCOVERY: Duration = Duration::from_secs(30);
/// How long one round may take before the run is declared lost.
const ROUND_TIMEOUT: Duration = Duration::from_secs(2);

#[tokio::main(flavor = "multi_thread", worker_threads = 2)]
async fn main() -> anyhow::Result<()> {
    ros_common::assert_loopback_only_network();
    let mut args = std::env::args().skip(1);
    match args.next().as_deref() {
        Some("echo") => echo().await,
        Some("ping") => {
            let rounds = match args.next() {
                Some(r) => r
                    .parse()
                    .with_context(|| format!("ROUNDS: not a count: {r}"))?,
                None => 2000,
            };
            ping(rounds).await
        }
        _ => bail!("usage: hop_latency echo | hop_latency ping [ROUNDS]"),
    }
}

async fn echo() -> anyhow::Result<()> {
    let mut node = RosNode::builder("hop_echo").build()?;
    let pings = node.create_subscription::<PointStamped>(PING, &qos::reliable(10))?;
    let pongs = node.create_publisher::<PointStamped>(PONG, &qos::reliable(10))?;
    let stream = pings.async_stream();
    futures::pin_mut!(stream);
    loop {
        tokio::select! {
            sample = next_sample(&mut stream, &pings) => match sample {
                Some(Ok((message, _))) => {
                    if let Err(e) = pongs.publish(message) {
                        eprintln!("hop_latency echo: publishing {PONG}: {e:?}");
                    }
                }
                Some(Err(e)) => eprintln!("hop_latency echo: reading {PING}: {e:?}"),
                None => break,
            },
            _ = ros_common::shutdown_signal() => break,
        }
    }
    node.shutdown().await;
    Ok(())
}

async fn ping(rounds: usize) -> anyhow::Result<()> {
    if rounds == 0 {
        bail!("ROUNDS must be at least 1");
    }
    let mut node = RosNode::builder("hop_ping").build()?;
    let pings = node.create_publisher::<PointStamped>(PING, &qos::reliable(10))?;
    let pongs = node.create_subscription::<PointStamped>(PONG, &qos::reliable(10))?;
    let stream = pongs.async_stream();
    futures::pin_mut!(stream);
    let message = |sequence: usize| {
        let mut m = PointStamped::default();
        m.point.x = sequence as f64;
        m
    };
    // Discovery: the first pings after matching may be lost; repeat until one comes back.
    let started = Instant::now();
    loop {
        if started.elapsed() > DISCOVERY {
            bail!("no pong within {DISCOVERY:?}: is `hop_latency echo` running in this namespace?");
        }
        pings
            .publish(message(0))
            .map_err(|e| anyhow::anyhow!("{e:?}"))?;
        let answer =
            tokio::time::timeout(Duration::from_millis(100), next_sample(&mut stream, &pongs));
        if let Ok(Some(Ok(_))) = answer.await {
            break;
        }
    }
    // Drain late pongs of the discovery pings.
    while let Ok(Some(Ok(_))) =
        tokio::time::timeout(Duration::from_millis(200), next_sample(&mut stream, &pongs)).await
    {
    }
    let mut round_trips = Vec::with_capacity(rounds);
    for sequence in 1..=rounds {
        let sent = Instant::now();
        pings
            .publish(message(sequence))
            .map_err(|e| anyhow::anyhow!("{e:?}"))?;
        loop {
            let answer =
                tokio::time::timeout(ROUND_TIMEOUT, next_sample(&mut stream, &pongs)).await;
            match answer {
                Err(_) => bail!("round {sequence}: no pong within {ROUND_TIMEOUT:?}"),
                Ok(None) => bail!("round {sequence}: {PONG} ended"),
                Ok(Some(Err(e))) => bail!("round {sequence}: reading {PONG}: {e:?}"),
                Ok(Some(Ok((pong, _)))) if pong.point.x == sequence as f64 => break,
                Ok(Some(Ok(_))) => continue,
            }
        }
        round_trips.push(sent.elapsed());
    }
    round_trips.sort();
    let ms = |d: Duration| d.as_secs_f64() * 1e3;
    let median = round_trips[round_trips.len() / 2];
    let p99 = round_trips[(round_trips.len() * 99).div_ceil(100) - 1];
    println!(
        "one DDS hop between two processes (PointStamped, reliable, {rounds} round trips): \
         round trip median {:.3} ms, p99 {:.3} ms; one hop {:.3} ms",
        ms(median),
        ms(p99),
        ms(median) / 2.0
    );
    node.shutdown().await;
    Ok(())
}
