#[derive(clap::Args)]
pub struct Args {}
pub fn main(_a: Args) -> Result<i32, String> {
    Err("bench not built yet".into())
}
