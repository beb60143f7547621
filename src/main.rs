fn main() -> std::process::ExitCode {
    dempipe::cli::main()
}
