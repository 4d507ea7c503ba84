//! `imc_tool`: IMC streams and DUNE logs for people and scripts.
fn main() {
    println!("imc_tool: not implemented yet");
}
