//! Real-time tests on a shared machine: a run its timing disturbed is run
//! again.

/// Runs `attempt` — a real-time launch and its checks — again, up to three
/// times in all, while the machine's timing disturbs it (`Err`, saying how:
/// a message late in the first seconds, a stall): such a run says nothing of
/// the code. Three disturbed fail; anything that is not timing panics at once,
/// in the attempt.
pub fn on_time(mut attempt: impl FnMut(u32) -> Result<(), String>) {
    let mut disturbed = Vec::new();
    for k in 1..=3 {
        match attempt(k) {
            Ok(()) => return,
            Err(why) => {
                println!("attempt {k} disturbed by timing: {why}");
                disturbed.push(why);
            }
        }
    }
    panic!("every attempt was disturbed by timing: {disturbed:?}");
}
