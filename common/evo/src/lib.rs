//! `bha-evo`: controller designers (NEAT, HyperNEAT, a standard GA) driven one generation at a
//! time through an ask/tell interface, and the decoders that turn a genome into phase offsets.
