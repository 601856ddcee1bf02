//! The linker's integration tests in one binary: errors, features, prog1 against the
//! binutils golden data, and the seed's command files. `link_common` holds their shared
//! object builders and golden-file paths.

mod link_common;

mod errors;
mod features;
mod prog1;
mod seed_cmd;
