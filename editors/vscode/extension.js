// The ABPL extension: starts `abplc lsp` (stdio) and connects it to every .abpl file.
"use strict";

const vscode = require("vscode");
const { LanguageClient, TransportKind } = require("vscode-languageclient/node");

let client;

function activate(context) {
  const config = vscode.workspace.getConfiguration("abpl");
  const command = config.get("server.command", "abplc");
  const args = ["lsp", ...config.get("server.extraArgs", [])];
  const serverOptions = {
    run: { command, args, transport: TransportKind.stdio },
    debug: { command, args, transport: TransportKind.stdio },
  };
  const clientOptions = {
    documentSelector: [{ scheme: "file", language: "abpl" }],
    synchronize: { fileEvents: vscode.workspace.createFileSystemWatcher("**/*.abpl") },
  };
  client = new LanguageClient("abpl", "ABPL language server", serverOptions, clientOptions);
  context.subscriptions.push({ dispose: () => client && client.stop() });
  return client.start();
}

function deactivate() {
  return client ? client.stop() : undefined;
}

module.exports = { activate, deactivate };
