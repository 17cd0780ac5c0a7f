-- Start the ABPL language server (`abplc lsp`) for every buffer of filetype `abpl`.
-- Works with Neovim 0.8+ (vim.lsp.start) and 0.7 (vim.lsp.start_client).
-- Set vim.g.abpl_lsp_cmd = { "/path/to/.venv/bin/abplc", "lsp" } before this runs to choose the executable.

local function root_of(bufnr)
  local name = vim.api.nvim_buf_get_name(bufnr)
  local dir = vim.fn.fnamemodify(name, ":p:h")
  local git = vim.fn.finddir(".git", dir .. ";")
  if git ~= "" then
    return vim.fn.fnamemodify(git, ":p:h:h")
  end
  return dir
end

local client_id = nil

vim.api.nvim_create_autocmd("FileType", {
  pattern = "abpl",
  callback = function(args)
    local config = {
      name = "abpl",
      cmd = vim.g.abpl_lsp_cmd or { "abplc", "lsp" },
      root_dir = root_of(args.buf),
    }
    if vim.lsp.start then
      vim.lsp.start(config)
    else
      if client_id == nil or vim.lsp.get_client_by_id(client_id) == nil then
        client_id = vim.lsp.start_client(config)
      end
      vim.lsp.buf_attach_client(args.buf, client_id)
    end
  end,
})
