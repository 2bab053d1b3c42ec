// The VS Code client of `mdlc lsp`: starts the language server for step scripts and behavior
// XML files, with the robot the settings name.
const vscode = require("vscode");
const { LanguageClient } = require("vscode-languageclient/node");

let client;

function activate(context) {
  const config = vscode.workspace.getConfiguration("mdlc");
  const robot = config.get("robot");
  const server = { command: config.get("path") || "mdlc", args: ["lsp"] };
  client = new LanguageClient(
    "mdlc",
    "mdlc",
    { run: server, debug: server },
    {
      documentSelector: [
        { scheme: "file", language: "mdlc-step" },
        { scheme: "file", language: "xml" },
      ],
      initializationOptions: robot ? { robot } : {},
    }
  );
  context.subscriptions.push({ dispose: () => client && client.stop() });
  return client.start();
}

function deactivate() {
  return client ? client.stop() : undefined;
}

module.exports = { activate, deactivate };
