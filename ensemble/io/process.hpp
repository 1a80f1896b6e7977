#pragma once
/// Running a helper program (gnuplot) without a shell: posix_spawnp with an argument vector,
/// so no file name is ever interpreted. And gnuplot's own quoting of a string.
#include <string>
#include <vector>

namespace sdem {

/// Runs args[0] (looked up in PATH) with its arguments, stdin/stdout inherited, stderr too unless
/// `stderr_path` names a file to write it to; its exit status, or -1 when it could not be started
/// or did not exit normally.
int run_program(const std::vector<std::string>& args, const std::string& stderr_path = "");

/// A gnuplot single-quoted string literal: a quote inside is written twice.
std::string gnuplot_quote(const std::string& text);

}  // namespace sdem
