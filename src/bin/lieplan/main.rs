//! The `lieplan` command: a thin shell over the library. `cli.rs` parses the command line
//! and prints; `bench.rs` is `lieplan bench`.

mod bench;
mod cli;

fn main() {
    std::process::exit(cli::main());
}
