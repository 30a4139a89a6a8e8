//! The HTTP side of `qsrmicro ui`: the page's files (compiled into the binary), the map
//! list, and `/ws`, the game's WebSocket. A WebSocket whose `Origin` is not this server
//! is refused (a page elsewhere cannot drive a local game); one game has one player at
//! a time, and a second connection is told so and closed.

use super::App;
use super::session::{self, Params};
use axum::Router;
use axum::extract::ws::{Message as WsMessage, WebSocket, WebSocketUpgrade};
use axum::extract::{ConnectInfo, Query, State};
use axum::http::{HeaderMap, StatusCode, header};
use axum::response::{IntoResponse, Response};
use axum::routing::get;
use std::net::SocketAddr;
use std::sync::Arc;
use tracing::warn;

/// The page's files: path, content type, bytes.
const ASSETS: &[(&str, &str, &str)] = &[
    (
        "/",
        "text/html; charset=utf-8",
        include_str!("page/index.html"),
    ),
    (
        "/style.css",
        "text/css; charset=utf-8",
        include_str!("page/style.css"),
    ),
    (
        "/app.js",
        "text/javascript; charset=utf-8",
        include_str!("page/app.js"),
    ),
    (
        "/net.js",
        "text/javascript; charset=utf-8",
        include_str!("page/net.js"),
    ),
    (
        "/render.js",
        "text/javascript; charset=utf-8",
        include_str!("page/render.js"),
    ),
    (
        "/controls.js",
        "text/javascript; charset=utf-8",
        include_str!("page/controls.js"),
    ),
];

/// The server's routes.
pub fn router(app: Arc<App>) -> Router {
    let mut r = Router::new();
    for &(path, kind, body) in ASSETS {
        r = r.route(
            path,
            get(move || async move {
                (
                    [
                        (header::CONTENT_TYPE, kind),
                        (header::CACHE_CONTROL, "no-cache"),
                    ],
                    body,
                )
            }),
        );
    }
    r.route("/ws", get(ws)).with_state(app)
}

/// Whether a WebSocket's `Origin` is this server (or absent: not a browser, e.g. a bot).
pub fn same_origin(headers: &HeaderMap) -> bool {
    let Some(origin) = headers.get(header::ORIGIN) else {
        return true;
    };
    let host = headers.get(header::HOST).and_then(|h| h.to_str().ok());
    match (origin.to_str().ok(), host) {
        (Some(o), Some(h)) => o.strip_prefix("http://") == Some(h),
        _ => false,
    }
}

async fn ws(
    State(app): State<Arc<App>>,
    ConnectInfo(peer): ConnectInfo<SocketAddr>,
    Query(params): Query<Params>,
    headers: HeaderMap,
    upgrade: WebSocketUpgrade,
) -> Response {
    if !same_origin(&headers) {
        warn!(
            "{peer}: WebSocket from a foreign origin {:?} refused",
            headers.get(header::ORIGIN)
        );
        return (
            StatusCode::FORBIDDEN,
            "this game accepts WebSockets only from its own page",
        )
            .into_response();
    }
    upgrade.on_upgrade(move |socket| serve_socket(socket, app, params, peer.to_string()))
}

/// Plays on the socket if the game is free; else says who plays and closes.
async fn serve_socket(mut socket: WebSocket, app: Arc<App>, params: Params, peer: String) {
    let Some(_seat) = app.take_seat(&peer) else {
        let holder = app.seat_holder().unwrap_or_default();
        let text = format!(
            "this game already has a player ({holder}); one connection plays at a time: close the other page, or connect again when it has left"
        );
        warn!("{peer}: refused: {text}");
        let msg = crate::protocol::Message::error(text);
        let mut line = crate::protocol::encode_line(&msg);
        line.pop();
        let _ = socket
            .send(WsMessage::Text(
                String::from_utf8_lossy(&line).into_owned().into(),
            ))
            .await;
        let _ = socket.send(WsMessage::Close(None)).await;
        return;
    };
    session::run(socket, app, params, peer).await;
}
