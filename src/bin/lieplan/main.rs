//! The `lieplan` command: a thin shell over the library. `cli.rs` parses the command line
//! and prints; `bench.rs` is `lieplan bench`.

mod bench;
mod cli;

fn main() {
    // SIGINT and SIGTERM remove the run's temporary files and exit with 130 or 143; should
    // the handler not start (it always does on Linux), the defaults stand: the next run
    // removes them
    let _ = lieplan::clean_up_on_signals();
    std::process::exit(cli::main());
}
