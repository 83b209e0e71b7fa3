pub struct RerunSink;
