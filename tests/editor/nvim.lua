-- A session in Neovim's own language server client (headless), for tests/it/editor.rs: open the
-- file $MDLC_FILE with `$MDLC lsp`, and write what the editor received to $MDLC_OUT as JSON:
-- the diagnostics, after the first one's quick fix the diagnostics again, a hover and a completion.
local out = {}
local file, out_path = os.getenv("MDLC_FILE"), os.getenv("MDLC_OUT")

local function finish(err)
  if err then out.error = err end
  vim.fn.writefile({ vim.fn.json_encode(out) }, out_path)
  vim.cmd("qa!")
end

local ok, err = pcall(function()
  vim.cmd("edit " .. vim.fn.fnameescape(file))
  local buf = vim.api.nvim_get_current_buf()
  local id = vim.lsp.start_client({ name = "mdlc", cmd = { os.getenv("MDLC"), "lsp" }, root_dir = vim.fn.fnamemodify(file, ":h"),
    flags = { debounce_text_changes = 0 } })
  assert(id, "the client did not start")
  assert(vim.lsp.buf_attach_client(buf, id), "the client did not attach")
  local client = vim.lsp.get_client_by_id(id)

  local function diagnostics(n)
    local got = vim.wait(10000, function() return #vim.diagnostic.get(buf) == n end, 20)
    assert(got, "no " .. n .. " diagnostics within 10 s: " .. vim.inspect(vim.diagnostic.get(buf)))
    local list = {}
    for _, d in ipairs(vim.diagnostic.get(buf)) do
      table.insert(list, { line = d.lnum, col = d.col, end_line = d.end_lnum, end_col = d.end_col, severity = d.severity,
        code = d.user_data and d.user_data.lsp and d.user_data.lsp.code, message = d.message })
    end
    table.sort(list, function(a, b) return a.line < b.line end)
    return list
  end

  out.diagnostics = diagnostics(2)

  -- The quick fix of the first diagnostic, applied as the editor applies it.
  local first = out.diagnostics[1]
  local range = { start = { line = first.line, character = first.col }, ["end"] = { line = first.end_line, character = first.end_col } }
  -- The server finds the fixes by range; the context's diagnostics are Neovim's own copies.
  local actions = client.request_sync("textDocument/codeAction",
    { textDocument = { uri = vim.uri_from_bufnr(buf) }, range = range, context = { diagnostics = {} } }, 5000, buf)
  assert(actions and actions.result and actions.result[1], "no quick fix: " .. vim.inspect(actions))
  out.fix = actions.result[1].title
  vim.lsp.util.apply_workspace_edit(actions.result[1].edit, client.offset_encoding or "utf-16")
  out.fixed_line = vim.api.nvim_buf_get_lines(buf, first.line, first.line + 1, false)[1]
  out.after_fix = diagnostics(1)

  -- Hover on the knee's entity of the second diagnostic's line.
  local knee = out.after_fix[1].line
  local text = vim.api.nvim_buf_get_lines(buf, knee, knee + 1, false)[1]
  local col = assert(text:find("&RKnee;", 1, true), "no &RKnee; on line " .. knee)
  local hover = client.request_sync("textDocument/hover",
    { textDocument = { uri = vim.uri_from_bufnr(buf) }, position = { line = knee, character = col + 1 } }, 5000, buf)
  out.hover = hover and hover.result and hover.result.contents.value

  -- Completion of `&LAnk` typed on a new line.
  vim.api.nvim_buf_set_lines(buf, knee + 1, knee + 1, false, { '        <move id="&LAnk' })
  local line = knee + 1
  -- The change reaches the server first (the broken tag is checked and reported).
  vim.wait(10000, function()
    for _, d in ipairs(vim.diagnostic.get(buf)) do if d.lnum == line or d.lnum == line + 1 then return true end end
    return false
  end, 20)
  local items = client.request_sync("textDocument/completion",
    { textDocument = { uri = vim.uri_from_bufnr(buf) }, position = { line = line, character = #'        <move id="&LAnk' } }, 5000, buf)
  out.completion = {}
  local result = items and items.result or {}
  for _, item in ipairs(result.items or result) do table.insert(out.completion, item.label) end
end)
finish(not ok and tostring(err) or nil)
