//! The `reprise` command-line program.

fn main() {
    println!("reprise: work in progress");
}
