//! The README shows the Slurm recipe verbatim: its job-array block is
//! `scripts/slurm/montecarlo.sbatch`, which `scripts/slurm_test` submits on a real
//! cluster; a change to one without the other would leave the README untested.

mod common;

#[test]
fn the_readme_s_slurm_script_is_the_tested_file() {
    let readme = std::fs::read_to_string(common::root().join("README.md")).unwrap();
    let script = std::fs::read_to_string(common::root().join("scripts/slurm/montecarlo.sbatch")).unwrap();
    let block = format!("```sh\n{script}```");
    assert!(
        readme.contains(&block),
        "README.md's Slurm block differs from scripts/slurm/montecarlo.sbatch: paste the file into it"
    );
    assert!(readme.contains("sbatch --dependency=afterok:$jobid --wrap 'shipland merge mc/shard* --out mc/all'"));
    let test = std::fs::read_to_string(common::root().join("scripts/slurm_test")).unwrap();
    assert!(
        test.contains("--wrap 'shipland merge mc/shard* --out mc/all'"),
        "scripts/slurm_test no longer submits the README's merge as written"
    );
}
