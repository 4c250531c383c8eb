//! Monte Carlo campaigns: many runs of one graph, each with its own seed and drawn
//! parameters, in parallel, in shards, resumable; one row of results per run.
//!
//! Order: [`spec::read`] the campaign → [`runner::run`] its runs (or this shard's),
//! the model read and flattened once and each run built from it in memory, each
//! finished run appended to `DIR/rows.jsonl` at once → [`output::write_outputs`]
//! streams the rows in run order into `runs.csv` ([`table`]) and the statistics
//! ([`stats`]) of `campaign.json`; [`output::merge`] joins shard folders. Because each
//! run's inputs depend only on the campaign seed and the run's index ([`spec`]), and
//! the outputs read the rows in run order, `runs.csv` and `campaign.json` are
//! byte-identical for any number of threads and for shards merged versus one
//! process. Memory stays bounded: nothing holds all the rows ([`rows`]).

pub mod output;
pub mod rows;
pub mod runner;
pub mod spec;
pub mod stats;
pub mod table;
