//! `pa-graph run --live [ADDR]`: the recording's channels served while the run goes, over the
//! Foxglove WebSocket protocol (the official `foxglove` crate's server), bound to 127.0.0.1
//! unless another address is given. The messages are the file's (same topics, schemas and
//! JSON, log time = simulated time), handed over by the recorder's writer thread.

use foxglove::{ChannelBuilder, Context, PartialMetadata, RawChannel, Schema, WebSocketServer, WebSocketServerHandle};
use pa_graph_engine::record::{Extras, Tee};
use std::sync::Arc;

/// The running server; dropping it stops it.
pub struct Server {
    handle: Option<WebSocketServerHandle>,
}

/// Forwards every recorded channel and message to the server's context.
struct LiveTee {
    ctx: Arc<Context>,
    channels: Vec<Option<Arc<RawChannel>>>,
}

impl Tee for LiveTee {
    fn channel(&mut self, topic: &str, schema_name: &str, schema: &str) {
        let channel = ChannelBuilder::new(topic)
            .context(&self.ctx)
            .message_encoding("json")
            .schema(Schema::new(schema_name, "jsonschema", schema.as_bytes().to_vec()))
            .build_raw();
        self.channels.push(channel.ok());
    }

    fn message(&mut self, channel: usize, log_time: u64, data: &[u8]) {
        if let Some(Some(c)) = self.channels.get(channel) {
            c.log_with_meta(data, PartialMetadata { log_time: Some(log_time) });
        }
    }
}

/// Splits `HOST:PORT` (a bare `PORT` means 127.0.0.1).
fn parse(addr: &str) -> Result<(String, u16), String> {
    let (host, port) = addr.rsplit_once(':').unwrap_or(("127.0.0.1", addr));
    let host = if host.is_empty() { "127.0.0.1" } else { host.trim_matches(['[', ']']) };
    let port = port.parse().map_err(|_| format!("error: --live {addr}: expected HOST:PORT, e.g. 127.0.0.1:8765"))?;
    Ok((host.to_string(), port))
}

/// Starts the server on `addr` and adds its feed to `extras`; prints where it listens.
pub fn serve(addr: &str, extras: &mut Extras) -> Result<Server, String> {
    let (host, port) = parse(addr)?;
    let ctx = Context::new();
    let handle = WebSocketServer::new()
        .name("pa-graph")
        .context(&ctx)
        .bind(host.clone(), port)
        .start_blocking()
        .map_err(|e| format!("error: --live {addr}: cannot start the Foxglove WebSocket server: {e}"))?;
    eprintln!("live: Foxglove WebSocket server on ws://{host}:{}", handle.port());
    extras.tees.push(Box::new(LiveTee { ctx, channels: Vec::new() }));
    Ok(Server { handle: Some(handle) })
}

impl Drop for Server {
    fn drop(&mut self) {
        if let Some(h) = self.handle.take() {
            h.stop().wait_blocking();
        }
    }
}

#[cfg(test)]
mod tests {
    use super::parse;

    #[test]
    fn addresses_default_to_the_loopback() {
        assert_eq!(parse("8765"), Ok(("127.0.0.1".into(), 8765)));
        assert_eq!(parse(":9000"), Ok(("127.0.0.1".into(), 9000)));
        assert_eq!(parse("0.0.0.0:8765"), Ok(("0.0.0.0".into(), 8765)));
        assert!(parse("localhost:x").is_err());
    }
}
