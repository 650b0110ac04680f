fn main() {
    println!("sleigh-roll: under construction");
}
