//! Reading a subscription: its stream, with a fallback. A run's last result was seen to stay
//! in the reader until something else woke the stream up (a missed wake-up), so while waiting,
//! the reader is also polled every [`FALLBACK_POLL`].

use std::time::Duration;

use futures::{Stream, StreamExt};
use ros2_client::{MessageInfo, ReadResult, Subscription};
use serde::de::DeserializeOwned;

/// How often a waiting reader is polled besides its stream.
pub const FALLBACK_POLL: Duration = Duration::from_millis(50);

/// The next sample of `subscription`, from its `stream` (made by `async_stream()`) or, if the
/// stream missed it, from a poll. `None` once the stream ends. Cancel-safe, for `select!`.
pub async fn next_sample<M, S>(
    stream: &mut S,
    subscription: &Subscription<M>,
) -> Option<ReadResult<(M, MessageInfo)>>
where
    M: DeserializeOwned + 'static,
    S: Stream<Item = ReadResult<(M, MessageInfo)>> + Unpin,
{
    // Not `interval`, whose first tick is due at once: the timer wheel serves it on its next
    // turn (about a millisecond), which delayed every sample that was already there.
    let mut poll =
        tokio::time::interval_at(tokio::time::Instant::now() + FALLBACK_POLL, FALLBACK_POLL);
    loop {
        tokio::select! {
            biased;
            sample = stream.next() => return sample,
            _ = poll.tick() => {
                if let Ok(Some(sample)) = subscription.take() {
                    return Some(Ok(sample));
                }
            }
        }
    }
}
