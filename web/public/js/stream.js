// The live stream (/api/v1/stream): subscribes, hands frames on by topic,
// reconnects with a back-off, and tells the page when it is down or losing
// frames. It authenticates with the session cookie alone (the browser sends
// it with the upgrade); a close for policy (1008) means the login ended and
// raises "pickcell:session-ended" on window for the shell.

export class Stream {
  constructor(topics, handlers, onStatus) {
    this.topics = topics;
    this.handlers = handlers;
    this.onStatus = onStatus;
    this.closed = false;
    this.delay = 500;
    this.lostAt = 0;
    this.connect();
  }

  connect() {
    const scheme = location.protocol === "https:" ? "wss" : "ws";
    this.ws = new WebSocket(`${scheme}://${location.host}/api/v1/stream`);
    this.ws.onopen = () => {
      this.delay = 500;
      this.ws.send(JSON.stringify({ subscribe: this.topics }));
      this.onStatus({ connected: true, lost: 0 });
    };
    this.ws.onmessage = (event) => {
      const frame = JSON.parse(event.data);
      if (frame.topic === "lost") {
        this.lostAt = performance.now();
        this.onStatus({ connected: true, lost: frame.frames });
        return;
      }
      if (this.lostAt && performance.now() - this.lostAt > 3000) {
        this.lostAt = 0;
        this.onStatus({ connected: true, lost: 0 });
      }
      const handler = this.handlers[frame.topic];
      if (handler) handler(frame);
    };
    this.ws.onclose = (event) => {
      if (this.closed) return;
      // 1008: the server ended the stream because its login no longer holds
      // (locked, removed, new password, logout, expiry). Reconnecting cannot help.
      if (event.code === 1008) {
        this.closed = true;
        window.dispatchEvent(new CustomEvent("pickcell:session-ended", { detail: event.reason }));
        return;
      }
      this.onStatus({ connected: false, lost: 0 });
      setTimeout(() => !this.closed && this.connect(), this.delay);
      this.delay = Math.min(this.delay * 2, 8000);
    };
    this.ws.onerror = () => {};
  }

  close() {
    this.closed = true;
    this.ws.close();
  }
}
