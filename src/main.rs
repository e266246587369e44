//! The `lieplan` command: a thin shell over the library (see `lieplan::cli`).

fn main() {
    std::process::exit(lieplan::cli::main());
}
