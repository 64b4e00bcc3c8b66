//! `tbus`: runs the trolleybus vertical-dynamics study.

fn main() {
    println!("tbus: the study is not wired up yet");
}
