"""./sos bench replay: the parts that need no master (arguments, bus statistics of both clients)."""
from types import SimpleNamespace

from sos_py.ros import replay_bench


def test_bad_cloud_rates_are_refused_with_a_message(capsys):
    assert replay_bench.main(["--bag", "x.bag", "--cloud-rates", "5,fast"]) == 2
    assert "--cloud-rates wants numbers" in capsys.readouterr().err


def test_cloud_counts_read_rospy_and_roscpp_bus_stats(monkeypatch):
    # rospy answers [code, text, [pub, sub, srv]], roscpp [pub, sub]; a connection is
    # [id, bytes, messages, drops, connected]; counts only grow while its publisher lives
    answers = {"/a": [1, "", [[], [["/camera/depth_registered/points", [[7, 10**9, 12, -1, True]]]], []]],
               "/b": [[], [["/camera/depth_registered/points_throttled", [[3, -5, 4, 0, 0]]],
                           ["/tf", [[4, 100, 99, 0, 0]]]]]}

    class Proxy:
        def __init__(self, uri):
            self.uri = uri

        def getBusStats(self, _caller):
            return answers[self.uri]

    import rosgraph
    monkeypatch.setattr(rosgraph, "Master", lambda _name: SimpleNamespace(lookupNode=lambda n: n))
    monkeypatch.setattr("xmlrpc.client.ServerProxy", Proxy)
    seen = {("a", "/camera/depth_registered/points", 7): 20}
    replay_bench._cloud_counts(["a", "b"], seen)
    assert seen == {("a", "/camera/depth_registered/points", 7): 20,
                    ("b", "/camera/depth_registered/points_throttled", 3): 4}
