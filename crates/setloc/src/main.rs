//! `setloc` command-line interface (thin: parsing, reporting, pictures).
fn main() {
    println!("setloc {}", env!("CARGO_PKG_VERSION"));
}
