//! What the benches share: the plain baseline of reading XML.

/// The events quick-xml reads from `bytes`, with no checking: how fast XML can be read at all.
pub fn xml_events_only(bytes: &[u8]) -> usize {
    let mut reader = quick_xml::Reader::from_reader(bytes);
    let mut buf = Vec::new();
    let mut n = 0;
    while let Ok(e) = reader.read_event_into(&mut buf) {
        if matches!(e, quick_xml::events::Event::Eof) {
            break;
        }
        n += 1;
        buf.clear();
    }
    n
}
