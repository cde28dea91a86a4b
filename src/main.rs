fn main() {
    std::process::exit(pdamp::cli::main());
}
