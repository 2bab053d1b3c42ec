//! `mdlc lsp`: a language server for every language mdlc reads, over the Language Server
//! Protocol (the `lsp-server` scaffold and the `lsp-types` of rust-analyzer). Each open document
//! is checked as `mdlc check` checks a file ([`doc::Document`]) whenever it changes, and its
//! diagnostics are published; hover, completion, go to definition, quick fixes and the outline
//! are answered from that check ([`features`]). docs/editors.md sets up the editors.

pub mod doc;
pub mod features;
pub mod find;

use crate::robot::Robot;
use doc::Document;
use lsp_server::{Connection, ErrorCode, Message, Notification, Request, Response};
use lsp_types as lsp;
use lsp_types::notification::{self as note, Notification as _};
use lsp_types::request::{self as req, Request as _};
use std::collections::HashMap;

/// Why the server stopped other than by the client's `shutdown` and `exit`.
#[derive(Debug, thiserror::Error)]
pub enum LspError {
    #[error("the connection to the editor failed: {0}")]
    Protocol(#[from] lsp_server::ProtocolError),
    #[error("the connection to the editor closed")]
    Closed,
    #[error("the editor sent what is not the Language Server Protocol: {0}")]
    Json(#[from] serde_json::Error),
}

/// What the server says it can do.
pub fn capabilities() -> lsp::ServerCapabilities {
    lsp::ServerCapabilities {
        text_document_sync: Some(lsp::TextDocumentSyncCapability::Kind(lsp::TextDocumentSyncKind::FULL)),
        hover_provider: Some(lsp::HoverProviderCapability::Simple(true)),
        completion_provider: Some(lsp::CompletionOptions {
            trigger_characters: Some(vec!["&".into(), "$".into(), "<".into(), "\"".into(), ".".into()]),
            ..Default::default()
        }),
        definition_provider: Some(lsp::OneOf::Left(true)),
        code_action_provider: Some(lsp::CodeActionProviderCapability::Simple(true)),
        document_symbol_provider: Some(lsp::OneOf::Left(true)),
        ..lsp::ServerCapabilities::default()
    }
}

/// The editor's settings, from `initializationOptions`: `{"robot": "t1"}` checks every file
/// against that built-in robot (as `mdlc check --robot t1`).
#[derive(Debug, Default, serde::Deserialize)]
struct Settings {
    robot: Option<String>,
}

/// Serves one editor on `connection` until it shuts the server down. `robot`: the robot every
/// file is checked against (`mdlc lsp --robot`), else the editor's setting, else each file's own.
pub fn serve(connection: &Connection, robot: Option<Robot>) -> Result<(), LspError> {
    let caps = serde_json::to_value(capabilities())?;
    let init = connection.initialize(caps)?;
    let params: lsp::InitializeParams = serde_json::from_value(init)?;
    let settings: Settings = params.initialization_options.map(serde_json::from_value).transpose()?.unwrap_or_default();
    let robot = robot.or_else(|| settings.robot.as_deref().and_then(Robot::builtin));
    let mut server = Server { docs: HashMap::new(), robot, connection };
    for message in &connection.receiver {
        match message {
            Message::Request(request) => {
                if connection.handle_shutdown(&request)? {
                    return Ok(());
                }
                let response = server.request(request);
                server.send(Message::Response(response))?;
            }
            Message::Notification(n) => server.notification(n)?,
            Message::Response(_) => {}
        }
    }
    Err(LspError::Closed)
}

struct Server<'c> {
    docs: HashMap<lsp::Uri, Document>,
    robot: Option<Robot>,
    connection: &'c Connection,
}

impl Server<'_> {
    fn send(&self, m: Message) -> Result<(), LspError> {
        self.connection.sender.send(m).map_err(|_| LspError::Closed)
    }

    fn notification(&mut self, n: Notification) -> Result<(), LspError> {
        match n.method.as_str() {
            note::DidOpenTextDocument::METHOD => {
                let p: lsp::DidOpenTextDocumentParams = serde_json::from_value(n.params)?;
                let d = p.text_document;
                self.open(d.uri, d.version, d.text)
            }
            note::DidChangeTextDocument::METHOD => {
                let p: lsp::DidChangeTextDocumentParams = serde_json::from_value(n.params)?;
                // Full sync: the last change is the whole text.
                match p.content_changes.into_iter().last() {
                    Some(change) => self.open(p.text_document.uri, p.text_document.version, change.text),
                    None => Ok(()),
                }
            }
            note::DidCloseTextDocument::METHOD => {
                let p: lsp::DidCloseTextDocumentParams = serde_json::from_value(n.params)?;
                self.docs.remove(&p.text_document.uri);
                self.publish(&p.text_document.uri, Vec::new(), None)
            }
            _ => Ok(()),
        }
    }

    /// Checks the document's new text and publishes its diagnostics.
    fn open(&mut self, uri: lsp::Uri, version: i32, text: String) -> Result<(), LspError> {
        let name = uri.as_str().rsplit('/').next().unwrap_or("").to_string();
        let doc = Document::new(&name, version, text, self.robot.as_ref());
        let diagnostics = if doc.is_behavior() { features::diagnostics(&doc, &uri) } else { Vec::new() };
        self.docs.insert(uri.clone(), doc);
        self.publish(&uri, diagnostics, Some(version))
    }

    fn publish(&self, uri: &lsp::Uri, diagnostics: Vec<lsp::Diagnostic>, version: Option<i32>) -> Result<(), LspError> {
        let params = lsp::PublishDiagnosticsParams { uri: uri.clone(), diagnostics, version };
        self.send(Message::Notification(Notification::new(note::PublishDiagnostics::METHOD.into(), params)))
    }

    fn request(&self, r: Request) -> Response {
        let id = r.id.clone();
        match self.answer(r) {
            Ok(value) => Response::new_ok(id, value),
            Err((code, message)) => Response::new_err(id, code as i32, message),
        }
    }

    fn doc(&self, uri: &lsp::Uri) -> Result<&Document, (ErrorCode, String)> {
        self.docs.get(uri).ok_or_else(|| (ErrorCode::InvalidParams, format!("`{}` is not open", uri.as_str())))
    }

    fn answer(&self, r: Request) -> Result<serde_json::Value, (ErrorCode, String)> {
        let bad = |e: serde_json::Error| (ErrorCode::InvalidParams, e.to_string());
        let json = |v: serde_json::Result<serde_json::Value>| v.map_err(|e| (ErrorCode::InternalError, e.to_string()));
        match r.method.as_str() {
            req::HoverRequest::METHOD => {
                let p: lsp::HoverParams = serde_json::from_value(r.params).map_err(bad)?;
                let at = p.text_document_position_params;
                json(serde_json::to_value(features::hover(self.doc(&at.text_document.uri)?, at.position)))
            }
            req::Completion::METHOD => {
                let p: lsp::CompletionParams = serde_json::from_value(r.params).map_err(bad)?;
                let at = p.text_document_position;
                json(serde_json::to_value(features::complete(self.doc(&at.text_document.uri)?, at.position)))
            }
            req::GotoDefinition::METHOD => {
                let p: lsp::GotoDefinitionParams = serde_json::from_value(r.params).map_err(bad)?;
                let at = p.text_document_position_params;
                let uri = at.text_document.uri;
                // A `file:` document's directory, where the entity file it names is.
                let dir = file_path(&uri).and_then(|p| p.parent().map(std::path::Path::to_path_buf));
                let found = features::definition(self.doc(&uri)?, &uri, dir.as_deref(), at.position).map(lsp::GotoDefinitionResponse::Scalar);
                json(serde_json::to_value(found))
            }
            req::CodeActionRequest::METHOD => {
                let p: lsp::CodeActionParams = serde_json::from_value(r.params).map_err(bad)?;
                let uri = p.text_document.uri;
                json(serde_json::to_value(features::code_actions(self.doc(&uri)?, &uri, p.range)))
            }
            req::DocumentSymbolRequest::METHOD => {
                let p: lsp::DocumentSymbolParams = serde_json::from_value(r.params).map_err(bad)?;
                json(serde_json::to_value(features::symbols(self.doc(&p.text_document.uri)?)))
            }
            other => Err((ErrorCode::MethodNotFound, format!("mdlc lsp does not answer `{other}`"))),
        }
    }
}

/// The path of a `file:` URI (its `%XX` escapes decoded, by the URI's own type).
fn file_path(uri: &lsp::Uri) -> Option<std::path::PathBuf> {
    let file = uri.scheme().is_some_and(|s| s.as_str().eq_ignore_ascii_case("file"));
    file.then(|| uri.path().as_estr().decode().into_string().ok()).flatten().map(|p| std::path::PathBuf::from(p.into_owned()))
}

#[cfg(test)]
mod tests {
    #[test]
    fn a_file_uri_is_its_path_with_escapes_decoded() {
        let uri: lsp_types::Uri = "file:///tmp/my%20kicks/kick.xml".parse().unwrap();
        assert_eq!(super::file_path(&uri), Some("/tmp/my kicks/kick.xml".into()));
        let other: lsp_types::Uri = "untitled:Untitled-1".parse().unwrap();
        assert_eq!(super::file_path(&other), None);
    }
}
