// What a session says was measured, from the window: the user types the
// sample, operator and notes, aligns, and the session records them with the
// software version, units and calibration; the fields are still there in the
// next window; a shown session can be relabelled; the window exports the
// session as HDF5 and the spectra as CSV with the metadata as "#" lines.
#include <QFile>
#include <QLineEdit>
#include <QPlainTextEdit>

#include "gui_test_support.hpp"
#include "version.hpp"

using namespace ringalign;
using namespace ringalign::ui;
using namespace ringalign::ui::test;

class SessionRecordTest : public QObject {
    Q_OBJECT
private slots:
    void aRunRecordsWhatTheUserTyped() {
        QTemporaryDir out;
        {
            MainWindow window;
            window.show();
            child<QSpinBox>(window, "paceSpin")->setValue(0);
            QTest::keyClicks(child<QLineEdit>(window, "sampleIdEdit"), "wafer 7, die C2");
            QTest::keyClicks(child<QLineEdit>(window, "operatorEdit"), "A. N. Engineer");
            QTest::keyClicks(child<QPlainTextEdit>(window, "notesEdit"), "probe re-seated");
            QVERIFY(!child<QPushButton>(window, "relabelButton")->isEnabled());  // nothing shown yet
            QVERIFY(pickDie(window, "C"));
            typeTarget(window, 1550.6);
            QSignalSpy finished(&window, &MainWindow::alignmentFinished);
            click(window, "alignButton");
            QVERIFY(finished.wait(120000));
            QVERIFY(window.lastSession().has_value());
            const Session& s = *window.lastSession();
            QCOMPARE(s.labels.sampleId, std::string("wafer 7, die C2"));
            QCOMPARE(s.labels.operatorName, std::string("A. N. Engineer"));
            QCOMPARE(s.labels.notes, std::string("probe re-seated"));
            QCOMPARE(s.softwareVersion, std::string(softwareVersion()));
            QCOMPARE(s.dropUnit, std::string("V"));
            QVERIFY(s.calibration.is_object() && s.calibration.contains("responsivity_a_per_w"));

            // the CSV export carries it
            const QString csv = out.filePath("c2.csv");
            QVERIFY(window.exportSpectraCsv(csv));
            QFile file(csv);
            QVERIFY(file.open(QIODevice::ReadOnly));
            const QByteArray text = file.readAll();
            QVERIFY2(text.startsWith("# sample_id: \"wafer 7, die C2\"\n# operator: \"A. N. Engineer\"\n"),
                     text.left(200).constData());
            QCOMPARE(readSpectrumCsv(csv.toStdString()).size(), s.spectrumAfter.size());
            QVERIFY(QFile::exists(out.filePath("c2-initial.csv")));

            // HDF5: a real HDF5 file (the CLI tests read one back with h5py)
            const QString h5 = out.filePath("c2.h5");
            QVERIFY(window.exportSessionHdf5(h5));
            QFile h5File(h5);
            QVERIFY(h5File.open(QIODevice::ReadOnly));
            QCOMPARE(h5File.read(8), QByteArray("\x89HDF\r\n\x1a\n", 8));
            QVERIFY(!window.exportSessionHdf5(out.filePath("no/such/dir/c2.h5")));
            QVERIFY(window.statusError().contains("no/such/dir/c2.h5"));
        }
        // the next window starts with the same fields (QSettings), and relabels the session it opens
        MainWindow again;
        again.show();
        QCOMPARE(child<QLineEdit>(again, "sampleIdEdit")->text(), QString("wafer 7, die C2"));
        QCOMPARE(child<QPlainTextEdit>(again, "notesEdit")->toPlainText(), QString("probe re-seated"));
        const QString saved = out.filePath("c2.json");
        {
            Session s;
            s.labels.sampleId = "mislabelled";
            saveSession(s, saved.toStdString());
        }
        QVERIFY(again.openSession(saved));
        QVERIFY(child<QPushButton>(again, "relabelButton")->isEnabled());
        auto* sample = child<QLineEdit>(again, "sampleIdEdit");
        sample->selectAll();
        QTest::keyClicks(sample, "wafer 7, die C3");
        click(again, "relabelButton");
        QCOMPARE(again.lastSession()->labels.sampleId, std::string("wafer 7, die C3"));
        QVERIFY(again.saveSession(saved));
        QCOMPARE(loadSession(saved.toStdString()).labels.sampleId, std::string("wafer 7, die C3"));
    }
};

RINGALIGN_GUI_TEST_MAIN(SessionRecordTest)
#include "test_session_record.moc"
