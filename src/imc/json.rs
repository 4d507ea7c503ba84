//! JSON form of IMC packets (the `imc_tool decode`/`encode` format).
