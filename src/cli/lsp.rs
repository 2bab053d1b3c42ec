//! `mdlc lsp`: the language server on standard input and output, until the editor shuts it down.

use super::Error;

pub fn run(robot: Option<mdlc::robot::Robot>) -> Result<(), Error> {
    let (connection, io) = lsp_server::Connection::stdio();
    let served = mdlc::lsp::serve(&connection, robot);
    // The writer thread ends when the connection's sender is gone.
    drop(connection);
    let joined = io.join();
    served.map_err(|e| Error::Server(e.to_string()))?;
    joined.map_err(|e| Error::Server(format!("the connection to the editor failed: {e}")))
}
